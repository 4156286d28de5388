"""The robot: what it is (description, gripper geometry, kinematics) and the arm in the simulator.

:mod:`.description` validates the robot YAML and loads its URDF; :mod:`.gripper` measures the
parallel gripper from the URDF (``GripperGeometry``); :mod:`.kinematics` is Pinocchio FK/Jacobian/IK
(``Kinematics``); :mod:`.arm` loads the robot into a :class:`~pipeline.sim.world.World`
(``Robot``: commands and read-back).
"""
