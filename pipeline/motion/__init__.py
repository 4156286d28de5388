"""Plan and execute: a ``GraspPose`` and a place target become motion, and motion becomes physics.

:mod:`.planning` turns poses and joint targets into jerk-limited ``Segment`` s (ruckig; joint moves,
straight TCP lines, holds); :mod:`.execution` plays segments on a ``Robot`` in its ``World`` (the only
stage that steps physics) and returns an :mod:`.execution_log` ``ExecutionLog``; :mod:`.spline` is
the cubic spline of the straight lines' IK knots.
"""
