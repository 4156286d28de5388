"""Is the arm out of the camera's view at a pose? Judged by the links' collision hulls, not their boxes.

A link stands in the view when its collision hull (:mod:`pipeline.robot.link_shapes`), placed at
the pose by Pinocchio and cut at a plane just in front of the camera, projects onto the image
(:func:`pipeline.robot.clearance.links_in_view`). A link above the camera's height is therefore
no error: only the part of it in front of the camera counts. A bounding box refused poses whose
links pass near the view's corners without entering it (a UR3's upper arm, tilted).

World frame: the robot base, metres; the camera as mounted (``scene.camera``).
"""

from __future__ import annotations

import numpy as np

from ..camera import PinholeCamera
from .clearance import Clearance, Keepout, links_in_view
from .kinematics import Kinematics


def seen_links(kinematics: Kinematics, q: np.ndarray, camera: PinholeCamera) -> list[tuple[str, float]]:
    """(link, share of the image its hull covers) of every link the camera sees at arm joints ``q``
    (rad), the largest first; empty when the arm is out of the view."""
    placer = Clearance(kinematics.model, kinematics.shapes, Keepout(0.0, None, 0.0, 0.0))
    return links_in_view(placer.world_points(q), kinematics.shapes.links, camera)


def home_view_problem(kinematics: Kinematics, camera: PinholeCamera, robot: str) -> str | None:
    """One line naming the link that stands in the camera's view at home, with the numbers, or None."""
    seen = seen_links(kinematics, kinematics.home, camera)
    if not seen:
        return None
    link, share = seen[0]
    placer = Clearance(kinematics.model, kinematics.shapes, Keepout(0.0, None, 0.0, 0.0))
    z = np.concatenate(
        [
            p[np.asarray(names) == link, 2]
            for p, names in zip(placer.world_points(kinematics.home), kinematics.shapes.links, strict=True)
        ]
    )
    others = f" (and {len(seen) - 1} more)" if len(seen) > 1 else ""
    return (
        f"robot {robot}: at home (arm.home_deg) its link {link!r}{others} stands in the camera's view: its "
        f"collision hull covers {100.0 * share:.1f} % of the image, from {z.min():.3f} to {z.max():.3f} m up "
        f"(the camera at {float(camera.position_m[2]):.3f} m); choose a home pose that keeps the arm clear of it "
        f"(pickdemo robots init finds one)"
    )


__all__ = ["home_view_problem", "seen_links"]
