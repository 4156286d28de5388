"""The cell: a world with the robot standing at its table, checked to fit, built one way for every task.

:func:`open_cell` is the set-up the pick cycle (:mod:`pipeline.task.cycle`), clearing
(:mod:`pipeline.task.clear`) and the calibration check share: the robot description
(:mod:`pipeline.robot.description`) loaded once per process, a :class:`~pipeline.sim.world.World`
seeded by the trial's generator, the :class:`~pipeline.robot.arm.Robot` in it at home with its
kinematics built (a set-up cost, not a planning one), and the workspace checks
(:func:`pipeline.task.workspace.check_workspace`): a robot that does not fit the cell is refused
with one line before anything runs. Objects and the bin are the caller's (their order of draws
from the generator is each task's own); once they are in, :meth:`Cell.apply_faults` applies the
configured faults and gives the camera model the task trusts, the same way for every task.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..camera import PinholeCamera, model_camera
from ..robot.arm import Robot
from ..robot.description import load_robot_description
from ..settings import SceneSettings, Settings
from ..sim.world import World
from . import faults
from .workspace import check_workspace


@dataclass(frozen=True)
class Cell:
    """A world and the robot in it (close the world with :meth:`close` or ``with``).

    Attributes:
        world: the simulated cell (one PyBullet client).
        robot: the robot at home, its kinematics built.
        settings: the run's settings it was built from.
    """

    world: World
    robot: Robot
    settings: Settings

    def apply_faults(self, bodies: Iterable[int]) -> PinholeCamera:
        """Apply the configured faults (``settings.faults``) to the cell once the task's objects are
        in: each body's mass and friction, the gripper's force. Returns the camera model the
        pipeline trusts (the ``camera`` section), miscalibrated as the faults say: its draws from
        the world's generator come after the objects'. With no fault on, nothing changes and the
        model is :func:`~pipeline.camera.model_camera`'s."""
        f = self.settings.faults
        for body in bodies:
            faults.apply_to_world(self.world, self.robot, body, f)
        return faults.miscalibrated(model_camera(self.settings), f, self.world.rng)

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> Cell:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_cell(
    settings: Settings,
    rng: np.random.Generator,
    gui: bool = False,
    visuals: bool | str = False,
    scene: SceneSettings | None = None,
) -> Cell:
    """The cell of ``settings`` (module notes).

    Args:
        settings: the run's settings (the robot, the scene, the checks' place spot).
        rng: the trial's generator, handed to the world (its one source of randomness).
        gui: a PyBullet window.
        visuals: load the robot's visual meshes (for the GUI and videos).
        scene: the scene to build instead of ``settings.scene`` (calibration renders supersampled).

    Raises:
        ConfigError: the robot description is bad or the robot does not fit the cell.
    """
    description = load_robot_description(settings.robot.description)
    world = World(settings.scene if scene is None else scene, rng, gui=gui)
    try:
        robot = Robot(world, description, settings.robot, visuals=gui or visuals)
        robot.kinematics  # noqa: B018  (Pinocchio's model, built once here: a setup cost, not a plan cost)
        check_workspace(robot, settings)
    except BaseException:
        world.close()
        raise
    return Cell(world=world, robot=robot, settings=settings)


__all__ = ["Cell", "open_cell"]
