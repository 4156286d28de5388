"""The pick-and-place task: a cycle from capture to score, clearing a table, and the cell's side of
detection.

:mod:`.cell` sets up every task's cell (world, robot, workspace checks) and :mod:`.timing` times
every task's stages; :mod:`.cycle` runs one pick (``open_pick``, ``run_cycle`` -> :mod:`.cycle_result`);
:mod:`.clear` clears a table into a bin (``open_clear``, ``run_clear`` -> :mod:`.clear_result`). Detection: :mod:`.detection` is the paper's detector as the cell
runs it (approach openings, finer strides, the candidate choice of :mod:`.grasp_choice`, the box of
:mod:`.detector_box`); :mod:`.seam_pick` a seam detector's grasps; :mod:`.pick_candidates` either's
for a clearing pick; :mod:`.paper_pixel` the paper's grasp in camera pixels. :mod:`.cycle_plan` plans a
cycle, :mod:`.scoring` judges an ``ExecutionLog`` (-> ``Score``), :mod:`.faults` injects faults and
:mod:`.sensing` runs a capture through the sensor.
"""
