"""The simulated cell: the one owner of a PyBullet client.

A :class:`World` holds a private :class:`~pybullet_utils.bullet_client.BulletClient` (DIRECT by
default, GUI on request); every PyBullet call of the pipeline goes through ``world.bullet``, so
two worlds live side by side in one process without touching each other. Only this module and
:mod:`pipeline.robot.arm` use that client (``tests/test_layout.py``); everything else calls the
small, typed methods below (poses, velocities, bounding boxes, dynamics, closest points, rays,
rendering), which take and return numpy arrays and plain numbers. Physics advances in
fixed steps of ``1 / scene.physics_hz`` seconds and simulated time is ``step_count * time_step_s``
(never the wall clock). Randomness comes from the one ``numpy.random.Generator`` handed in.

The world holds the table (top at ``scene.table_height_m``, rendered without shadows): a uniform
``scene.table_rgba`` box (default white), or with ``scene.table_texture`` a printed top (wood,
checker, speckle; :mod:`pipeline.sim.table`) whose texture file lives in a temporary folder deleted
on :meth:`World.close`. It also holds the mounted camera (``scene.camera``, the simulator's ground
truth). It does not hold a robot: :class:`pipeline.robot.arm.Robot` loads itself into a world, and so
can any URDF (:meth:`World.load_urdf`), which is all an object check needs.

Poses are 4 x 4 ``T_world_body`` matrices of the body's base frame (for a URDF, the base link
frame; for a box made by :meth:`World.add_box`, its centre).
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .quiet import silenced_fds

with silenced_fds():  # PyBullet prints a build banner on import
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

from ..camera import PinholeCamera, RGBDFrame, rig_camera
from ..errors import InputError
from ..frames import T_from_pose, invert_T, make_T, pose_from_T
from ..settings import SceneSettings, render_problem
from .stereo import StereoModel, sensor_model, stereo_frame
from .table import NONE as NO_TEXTURE
from .table import table_mesh, texture_image

NO_BODY = -1
"""Segmentation value of a pixel that shows no body."""


@dataclass(frozen=True)
class DynamicsInfo:
    """A body's base as PyBullet loaded it (``getDynamicsInfo``).

    Attributes:
        mass_kg: mass, kg (0 for a static body).
        inertia_diagonal_kg_m2: (3,) principal moments of inertia about the inertial frame's axes.
        T_link_inertial: (4, 4) the inertial frame (centre of mass, principal axes) in the link frame.
    """

    mass_kg: float
    inertia_diagonal_kg_m2: np.ndarray
    T_link_inertial: np.ndarray


class World:
    """A headless (or GUI) PyBullet world with a table and a mounted top-down camera.

    Args:
        scene: physics, table, light and camera settings.
        rng: the run's random generator (seeded by the caller); stages draw from ``world.rng``.
        gui: open PyBullet's GUI instead of DIRECT.
    """

    def __init__(self, scene: SceneSettings, rng: np.random.Generator, gui: bool = False):
        self.scene = scene
        self.rng = rng
        with silenced_fds():  # PyBullet prints "argv[0]=" when it connects
            self.bullet = BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self._step_simulation = self.bullet.stepSimulation  # bound once (a BulletClient attribute read
        self._base_pose = self.bullet.getBasePositionAndOrientation  # builds a new partial each time)
        self._base_velocity = self.bullet.getBaseVelocity
        self.time_step_s = 1.0 / scene.physics_hz
        self.step_count = 0
        self.camera: PinholeCamera = rig_camera(scene.camera)
        self.sensor: StereoModel | None = sensor_model(scene.camera.sensor, scene.camera.stereo)
        self._texture_dir: tempfile.TemporaryDirectory | None = None
        self._T_link_inertial: dict[int, np.ndarray] = {}  # per body of load_urdf (see there)
        b = self.bullet
        b.resetSimulation()
        b.setPhysicsEngineParameter(fixedTimeStep=self.time_step_s)
        self.set_solver(scene.solver_iterations, scene.solver_residual_threshold)
        b.setGravity(0.0, 0.0, -scene.gravity_mps2)
        if gui:
            b.configureDebugVisualizer(b.COV_ENABLE_SHADOWS, int(scene.shadows))
        self.table_id = self._add_table()
        self._closed = False

    # --- lifetime ---------------------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the client and delete the table's texture file (idempotent)."""
        if not self._closed:
            self.bullet.disconnect()
            self._closed = True
        if self._texture_dir is not None:
            self._texture_dir.cleanup()
            self._texture_dir = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- time -------------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        """Simulated time since creation, seconds (``step_count * time_step_s``)."""
        return self.step_count * self.time_step_s

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` fixed steps."""
        step = self._step_simulation
        for _ in range(int(n)):
            step()
        self.step_count += int(n)

    def set_solver(self, iterations: int, residual_threshold: float, substeps: int = 1) -> None:
        """From now on the constraint solver runs at most ``iterations`` per step and stops early once
        no impulse changes by more than ``residual_threshold`` (N s); each step is ``substeps``
        solver steps of a ``substeps``-th of it (the step, and so simulated time, stays the same)."""
        self.bullet.setPhysicsEngineParameter(
            numSolverIterations=int(iterations),
            solverResidualThreshold=float(residual_threshold),
            numSubSteps=int(substeps) if substeps > 1 else 0,  # PyBullet: 0 is one step, n > 0 is n sub-steps
        )

    @contextmanager
    def solver_residual(self, threshold: float) -> Iterator[None]:
        """Run the solver to ``threshold`` (N s) inside the block, then back to ``scene.solver_residual_threshold``."""
        self.bullet.setPhysicsEngineParameter(solverResidualThreshold=float(threshold))
        try:
            yield
        finally:
            self.bullet.setPhysicsEngineParameter(solverResidualThreshold=self.scene.solver_residual_threshold)

    def steps_for(self, duration_s: float) -> int:
        """Number of physics steps covering ``duration_s`` seconds (rounded up)."""
        return int(np.ceil(duration_s / self.time_step_s - 1e-9))

    # --- the table --------------------------------------------------------------------------------

    @property
    def table_top_z(self) -> float:
        """z of the table top in the world, metres."""
        return self.scene.table_height_m

    def _add_table(self) -> int:
        """The static table box, top face at ``table_height_m``; plain or printed (``table_texture``)."""
        s = self.scene
        half = np.asarray(s.table_size_m) / 2.0
        centre = [s.table_center_xy_m[0], s.table_center_xy_m[1], s.table_height_m - half[2]]
        if s.table_texture == NO_TEXTURE:
            body = self.add_box(half, make_T(t=centre), rgba=s.table_rgba, mass=0.0)
        else:
            body = self._add_printed_table(half, make_T(t=centre))
        self.bullet.changeDynamics(body, -1, lateralFriction=s.table_lateral_friction)
        return body

    def _add_printed_table(self, half_extents_m: np.ndarray, T_world_table: np.ndarray) -> int:
        """A static box collider with a textured mesh visual (:mod:`pipeline.sim.table`); the tint is
        in the texture, the visual's colour is white with ``table_rgba``'s alpha."""
        b = self.bullet
        mesh = table_mesh(half_extents_m)
        vis = b.createVisualShape(
            b.GEOM_MESH,
            vertices=mesh.vertices,
            indices=mesh.indices,
            uvs=mesh.uvs,
            normals=mesh.normals,
            rgbaColor=[1.0, 1.0, 1.0, 1.0],
        )
        col = b.createCollisionShape(b.GEOM_BOX, halfExtents=[float(h) for h in half_extents_m])
        pos, quat = pose_from_T(T_world_table)
        body = b.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=pos,
            baseOrientation=quat,
            useMaximalCoordinates=True,
        )
        self._texture_dir = tempfile.TemporaryDirectory(prefix="pickdemo-table-")
        path = Path(self._texture_dir.name) / f"table_{self.scene.table_texture}.png"
        cv2.imwrite(str(path), texture_image(self.scene))
        tex = b.loadTexture(str(path))
        b.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1.0, 1.0, 1.0, float(self.scene.table_rgba[3])])
        return body

    # --- bodies -----------------------------------------------------------------------------------

    def add_box(
        self,
        half_extents_m,
        T_world_box: np.ndarray,
        rgba=(1.0, 1.0, 1.0, 1.0),
        mass: float = 0.0,
        collide: bool = True,
    ) -> int:
        """A box of half extents (3,) metres centred at ``T_world_box``; mass 0 makes it static.

        Returns:
            the PyBullet body id.
        """
        b = self.bullet
        half = [float(h) for h in half_extents_m]
        vis = b.createVisualShape(b.GEOM_BOX, halfExtents=half, rgbaColor=[float(c) for c in rgba])
        col = b.createCollisionShape(b.GEOM_BOX, halfExtents=half) if collide else -1
        pos, quat = pose_from_T(T_world_box)
        return b.createMultiBody(
            baseMass=float(mass),
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=pos,
            baseOrientation=quat,
            useMaximalCoordinates=True,  # a plain rigid body: cheaper contact rows than a multibody
        )

    def add_visual_mesh(
        self, vertices, indices, uvs, normals, T_world_body: np.ndarray | None = None, rgba=(1.0, 1.0, 1.0, 1.0)
    ) -> int:
        """A static, visual-only (non-colliding) triangle mesh body at ``T_world_body`` (default identity).

        Args:
            vertices: (V, 3) metres, body frame. indices: flat triangle vertex indices.
            uvs: (V, 2) texture coordinates. normals: (V, 3) vertex normals.

        Returns:
            the PyBullet body id.
        """
        b = self.bullet
        vis = b.createVisualShape(
            b.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            uvs=uvs,
            normals=normals,
            rgbaColor=[float(c) for c in rgba],
        )
        pos, quat = pose_from_T(np.eye(4) if T_world_body is None else T_world_body)
        return b.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis, basePosition=pos, baseOrientation=quat
        )

    def load_urdf(
        self,
        path: str | Path,
        T_world_base: np.ndarray | None = None,
        fixed: bool = False,
        scale: float = 1.0,
        flags: int = 0,
        inertia_from_file: bool = False,
        maximal: bool = False,
    ) -> int:
        """Load a URDF file with its base link at ``T_world_base`` (default identity).

        ``inertia_from_file`` keeps the file's inertia (``URDF_USE_INERTIA_FROM_FILE``; otherwise
        PyBullet replaces it by a box estimate); ``flags`` are further PyBullet URDF flags.
        ``maximal``: a one-link body becomes a plain rigid body (maximal coordinates) instead of a
        multibody: its contacts then take the cheaper rigid-body rows of the solver.

        Raises:
            InputError: the file is missing or PyBullet cannot parse it.
        """
        path = Path(path)
        if not path.is_file():
            raise InputError(f"URDF not found: {path}")
        pos, quat = pose_from_T(np.eye(4) if T_world_base is None else T_world_base)
        if inertia_from_file:
            flags = int(flags) | pybullet.URDF_USE_INERTIA_FROM_FILE
        try:
            body = self.bullet.loadURDF(
                str(path),
                pos,
                quat,
                useFixedBase=bool(fixed),
                globalScaling=float(scale),
                flags=int(flags),
                useMaximalCoordinates=bool(maximal),
            )
        except pybullet.error:
            raise InputError(f"PyBullet cannot load the URDF {path}") from None
        # The base pose PyBullet reports is the inertial frame; where it sits in the link frame is
        # measured here, once, against the link pose just given (getDynamicsInfo reports a zero
        # quaternion for it on a maximal-coordinate body).
        self._T_link_inertial[body] = invert_T(T_from_pose(pos, quat)) @ self.body_pose(body)
        return body

    def remove_body(self, body_id: int) -> None:
        """Remove a body from the world."""
        self.bullet.removeBody(int(body_id))
        self._T_link_inertial.pop(int(body_id), None)

    def body_pose(self, body_id: int) -> np.ndarray:
        """(4, 4) ``T_world_body`` of a body's base."""
        pos, quat = self.bullet.getBasePositionAndOrientation(int(body_id))
        return T_from_pose(pos, quat)

    def position_quat(self, body_id: int) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """A body's base position (metres) and orientation (quaternion xyzw), world frame, as plain
        tuples: the cheap read for a per-step log (:meth:`body_pose` builds the 4 x 4)."""
        return self._base_pose(int(body_id))

    def base_velocity(self, body_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(linear (3,) m/s, angular (3,) rad/s) velocity of a body's base, world frame."""
        lin, ang = self._base_velocity(int(body_id))
        return np.asarray(lin, dtype=float), np.asarray(ang, dtype=float)

    def slower_than(self, body_id: int, speed_m_s: float, spin_rad_s: float) -> bool:
        """Whether a body's base moves slower than ``speed_m_s`` and turns slower than ``spin_rad_s``."""
        lin, ang = self._base_velocity(int(body_id))
        return math.hypot(*lin) <= speed_m_s and math.hypot(*ang) <= spin_rad_s

    def put_to_sleep(self, body_id: int) -> None:
        """Let a body at rest sleep: the simulator skips it until an awake body touches it (then it
        wakes by itself), so a resting object costs nothing while the arm moves elsewhere."""
        b = self.bullet
        # Woken, it counts as moving (and stays awake) above scene.sleep_speed_m_s, not above
        # Bullet's default 0.8 m/s: a rigid body woken by a touch and slower than its threshold
        # would fall asleep again the moment the touch ends, mid-fall.
        b.changeDynamics(
            int(body_id),
            -1,
            sleepThreshold=self.scene.sleep_speed_m_s,
            activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING,
        )
        b.changeDynamics(int(body_id), -1, activationState=pybullet.ACTIVATION_STATE_SLEEP)

    def aabb(self, body_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(lower (3,), upper (3,)) corners of a body's axis-aligned bounding box, world frame, metres.

        PyBullet pads it (collision margin and more): a conservative box, not the exact extent.
        """
        lo, hi = self.bullet.getAABB(int(body_id))
        return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)

    def dynamics_info(self, body_id: int) -> DynamicsInfo:
        """Mass, principal inertia and inertial frame of a body's base, as PyBullet holds them."""
        info = self.bullet.getDynamicsInfo(int(body_id), -1)
        measured = self._T_link_inertial.get(int(body_id))  # bodies from load_urdf
        return DynamicsInfo(
            mass_kg=float(info[0]),
            inertia_diagonal_kg_m2=np.asarray(info[2], dtype=float),
            T_link_inertial=T_from_pose(info[3], info[4]) if measured is None else measured.copy(),
        )

    def scale_dynamics(self, body_id: int, mass_scale: float, friction_scale: float) -> None:
        """Scale a body's base mass (its inertia with it: the same shape, denser) and lateral friction."""
        b = self.bullet
        info = b.getDynamicsInfo(int(body_id), -1)
        b.changeDynamics(
            int(body_id),
            -1,
            mass=float(info[0]) * mass_scale,
            localInertiaDiagonal=[float(v) * mass_scale for v in info[2]],
            lateralFriction=float(info[1]) * friction_scale,
        )

    def save_state(self) -> int:
        """Save the whole simulation state in memory; returns its id (:meth:`restore_state`)."""
        return int(self.bullet.saveState())

    def restore_state(self, state_id: int) -> None:
        """Put the simulation back as it was at :meth:`save_state` (the same bodies must exist)."""
        self.bullet.restoreState(stateId=int(state_id))

    def remove_state(self, state_id: int) -> None:
        """Free a saved state."""
        self.bullet.removeState(int(state_id))

    def set_rolling_resistance(self, body_id: int, rolling_m: float, spinning_m: float) -> None:
        """Rolling and spinning friction (m) of every link of a body."""
        b = self.bullet
        for link in range(-1, b.getNumJoints(int(body_id))):
            b.changeDynamics(int(body_id), link, rollingFriction=float(rolling_m), spinningFriction=float(spinning_m))

    def contact_spread_deg(self, body_a: int, body_b: int, links_b: Sequence[int]) -> float:
        """Largest angle (deg, 0..90) between the lines of the normals of two cached contact points
        that push between ``body_a`` and ``links_b`` of ``body_b``: 0 for one point, or for points on
        parallel faces (two pads facing each other); 0 when none."""
        b, a, o = self.bullet, int(body_a), int(body_b)
        normals = [
            c[7] for link in links_b for c in b.getContactPoints(bodyA=a, bodyB=o, linkIndexB=int(link)) if c[9] > 0.0
        ]
        if len(normals) < 2:
            return 0.0
        n = np.array(normals, dtype=float)
        cos = np.abs(n @ n.T).min()
        return math.degrees(math.acos(float(np.clip(cos, 0.0, 1.0))))

    def forget_contacts(self, body_a: int, body_b: int, links_b: Sequence[int]) -> None:
        """Drop Bullet's cached contact points between every link of ``body_a`` and ``links_b`` of
        ``body_b``; the next step finds them afresh. Bullet keeps a contact's normal in the world
        frame: when two bodies turn together (an object held in a turning hand) the cached points
        neither drift nor get replaced, and their stale normals push the object sideways."""
        b, a, o = self.bullet, int(body_a), int(body_b)
        for link_a in range(-1, b.getNumJoints(a)):
            for link_b in links_b:
                b.setCollisionFilterPair(a, o, link_a, int(link_b), 0)
                b.setCollisionFilterPair(a, o, link_a, int(link_b), 1)

    def closest_distances(self, body_a: int, body_b: int, max_distance_m: float) -> np.ndarray:
        """Signed distances (metres, < 0 in penetration) of the closest point pairs of two bodies that
        are at most ``max_distance_m`` apart, as the collision detection sees them; empty if none."""
        points = self.bullet.getClosestPoints(int(body_a), int(body_b), float(max_distance_m))
        return np.array([p[8] for p in points], dtype=float)

    def ray_hits(self, starts: np.ndarray, ends: np.ndarray) -> list[int]:
        """Cast straight rays ``starts[k] -> ends[k]`` (world, metres); the first body each one hits,
        or :data:`NO_BODY`."""
        hits = self.bullet.rayTestBatch([[float(c) for c in p] for p in starts], [[float(c) for c in p] for p in ends])
        return [int(h[0]) for h in hits]

    def set_body_pose(self, body_id: int, T_world_body: np.ndarray) -> None:
        """Teleport a body's base (velocities zeroed)."""
        pos, quat = pose_from_T(T_world_body)
        self.bullet.resetBasePositionAndOrientation(int(body_id), pos, quat)
        self.bullet.resetBaseVelocity(int(body_id), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def set_texture(self, body_id: int, image_path: str | Path) -> int:
        """Put an image file on a body's base visual shape; returns the texture id."""
        tex = self.bullet.loadTexture(str(image_path))
        self.bullet.changeVisualShape(int(body_id), -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1])
        return tex

    def contact_points(self, body_a: int, body_b: int | None = None) -> list:
        """PyBullet contact points of ``body_a`` (with ``body_b`` if given) after the last step."""
        if body_b is None:
            return list(self.bullet.getContactPoints(bodyA=int(body_a)))
        return list(self.bullet.getContactPoints(bodyA=int(body_a), bodyB=int(body_b)))

    # --- rendering --------------------------------------------------------------------------------

    def _check_render_size(self, width: int, height: int) -> None:
        """``InputError`` for a render PyBullet must not be asked for (``scene.render_max_pixels``,
        ``render_max_mb``: 32768 x 32768 segfaults it), before it is asked."""
        problem = render_problem(width, height, self.scene.render_max_pixels, self.scene.render_max_mb)
        if problem is not None:
            raise InputError(f"render refused: {problem}")

    def render(self, camera: PinholeCamera | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Render through ``camera`` (default: the mounted camera) with TinyRenderer, shadows off.

        Each pixel averages ``scene.camera.supersample`` squared samples, as a real sensor pixel
        integrates light over its area (TinyRenderer alone has hard, aliased edges); depth and
        segmentation are taken from the sample nearest the pixel centre.

        Returns:
            rgb (H, W, 3) uint8; depth (H, W) metres along the optical axis; seg (H, W) int body ids.
        """
        cam = self.camera if camera is None else camera
        k = self.scene.camera.supersample
        fine = cam.supersampled(k) if k > 1 else cam
        self._check_render_size(fine.width, fine.height)
        s = self.scene
        b = self.bullet
        _, _, rgba, buf, seg = b.getCameraImage(
            fine.width,
            fine.height,
            viewMatrix=fine.view_matrix_gl(),
            projectionMatrix=fine.projection_matrix_gl(),
            lightDirection=list(s.light_direction),
            shadow=int(s.shadows),
            lightAmbientCoeff=s.light_ambient,
            lightDiffuseCoeff=s.light_diffuse,
            lightSpecularCoeff=s.light_specular,
            renderer=b.ER_TINY_RENDERER,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(fine.height, fine.width, 4)[..., :3]
        depth = np.asarray(buf, dtype=float).reshape(fine.height, fine.width)
        seg = np.asarray(seg, dtype=np.int64).reshape(fine.height, fine.width)
        if k > 1:
            blocks = rgb.reshape(cam.height, k, cam.width, k, 3).astype(np.float64)
            rgb = np.round(blocks.mean(axis=(1, 3))).astype(np.uint8)
            c = k // 2
            depth, seg = depth[c::k, c::k], seg[c::k, c::k]
        return np.ascontiguousarray(rgb), cam.depth_from_buffer(depth), np.ascontiguousarray(seg)

    def render_view(
        self, view_matrix: list[float], projection_matrix: list[float], width: int, height: int
    ) -> np.ndarray:
        """(height, width, 3) uint8 RGB through OpenGL matrices (16 floats column-major each, e.g.
        :meth:`PinholeCamera.view_matrix_gl`), TinyRenderer, PyBullet's default light, no shadows,
        no supersampling: a quick picture (a video frame), not a sensor image (:meth:`render`)."""
        self._check_render_size(width, height)
        b = self.bullet
        _, _, rgba, _, _ = b.getCameraImage(
            int(width),
            int(height),
            viewMatrix=list(view_matrix),
            projectionMatrix=list(projection_matrix),
            shadow=0,
            renderer=b.ER_TINY_RENDERER,
        )
        return np.ascontiguousarray(np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3])

    def capture(self, model: PinholeCamera | None = None) -> RGBDFrame:
        """Render the mounted camera through its sensor (``scene.camera.sensor``); the frame is
        interpreted with ``model`` (default: the truth)."""
        return self.capture_burst(model, 1)[0]

    def capture_burst(self, model: PinholeCamera | None = None, n: int = 1) -> list[RGBDFrame]:
        """``n`` frames of the still scene through the sensor: rendered once, each frame with its
        own sensor noise (:func:`~pipeline.sim.stereo.stereo_frame`, drawn from :attr:`rng` in
        frame order); with the ``ideal`` sensor the same exact frame ``n`` times."""
        rgb, depth, seg = self.render()
        camera = self.camera if model is None else model
        if self.sensor is None:
            return [RGBDFrame(rgb=rgb, depth_m=depth, seg=seg, camera=camera)] * n
        out = []
        for _ in range(n):
            seen = stereo_frame(rgb, depth, self.camera.K, self.sensor, self.rng)
            out.append(RGBDFrame(rgb=seen.rgb, depth_m=seen.depth_m, seg=seg, camera=camera))
        return out
