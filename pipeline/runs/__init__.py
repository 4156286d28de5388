"""Log and batch: what a run leaves on disk, and many runs at once.

:mod:`.report` turns a ``CycleResult`` into ``report.json`` and the pictures (the trajectory by
:mod:`.trajectory_plot`); :mod:`.runlog` names the run folders and writes the report. A bench (``pickdemo bench``) is
:mod:`.bench` (the run, resume, config checks) over :mod:`.trial` (one trial: run safely, written,
loaded) in :mod:`.workers` (forked processes) or :mod:`.ray_backend` (a Ray cluster, files shipped by
:mod:`.shipping`), summarised by :mod:`.summary` (with :mod:`.medians`) and drawn by :mod:`.pages`; clearing scenes are
:mod:`.clear_bench` and :mod:`.clear_report`; :mod:`.cycle_bench` is ``pickdemo bench-cycle``.
:mod:`.sheet` draws the objects' contact sheet (``pickdemo objects sheet``). Every file is written
atomically through :mod:`pipeline.atomic`.
"""
