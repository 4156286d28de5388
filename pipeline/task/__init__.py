"""The pick-and-place task: one cycle from capture to score, and the cell's side of detection.

:mod:`.cycle` runs the stages (``run_cycle`` -> ``CycleResult``); :mod:`.detection` is the cell's
detection (image + gripper + camera -> ``GraspPx``, with the approach openings, finer strides and the
candidate choice of :mod:`.grasp_choice`); :mod:`.detector_box` derives the detector's box (A, B)
from the gripper and the camera; :mod:`.scoring` judges an ``ExecutionLog`` (-> ``Score``).
"""
