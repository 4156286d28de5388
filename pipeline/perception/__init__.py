"""Perceive and locate: pixels to the world.

:mod:`.camera` is the pinhole model (``PinholeCamera``, ``RGBDFrame``); :mod:`.segmentation` turns an
``RGBDFrame`` into a ``SceneMask`` (the flattened object mask and height map the detector reads);
:mod:`.locate` takes the detector's ``GraspPx`` with the frame, the mask and the gripper's sizes to a
``GraspPose`` (TCP pose and jaw opening in the world).
"""
