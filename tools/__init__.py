"""Measurement tools: benchmarks and studies that print figures, run by ``make`` and tested, kept
out of the runtime package (``pipeline``) because a pick cycle never needs them.

* ``python -m tools.detector_benchmark``  the detector: reference vs fast vs a lower bound (``make bench-detector``)
* ``python -m tools.perception_bench``    perception's cost per frame, exact and fused (``make bench-perception``)
* ``python -m tools.scaling``             1 vs 2 workers, 1- vs 2-node Ray, the same trials (``make bench-scaling``)
* ``python -m tools.step10_study``        the paper's step 10 on thick bars: ellipse vs edges
* ``python -m tools.env_agreement``       the paper's detector through the gymnasium environment against bench

``pickdemo bench-cycle`` (``pipeline/runs/cycle_bench.py``, ``checkouts.py``) stays in the package:
it is a command users run.
"""
