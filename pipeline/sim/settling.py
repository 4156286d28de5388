"""Stepping a World until bodies come to rest: after a spawn, a drop, a place.

Simulated time only: each function steps the world and counts its steps, never a wall clock.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..settings import SceneSettings
from .world import World


def speed_m_s(world: World, body: int) -> float:
    """The body's linear speed, m/s."""
    lin, _ = world.base_velocity(body)
    return float(np.linalg.norm(lin))


def settle(world: World, body: int, rest_speed_m_s: float, max_s: float) -> float:
    """Step until the body moves slower than ``rest_speed_m_s`` (or ``max_s`` of simulated time
    passes); its final speed, m/s."""
    for _ in range(world.steps_for(max_s)):
        speed = speed_m_s(world, body)
        if speed <= rest_speed_m_s:
            return speed
        world.step()
    return speed_m_s(world, body)


def settle_all(world: World, body_ids: Sequence[int], scene: SceneSettings, max_s: float) -> int:
    """Step until every body has been at rest (``scene.sleep_speed_m_s`` / ``sleep_spin_rad_s``) for
    ``scene.sleep_after_steps`` steps, at most ``max_s``; then they sleep (``scene.sleep_at_rest``)
    until touched. The steps taken."""
    still = 0
    n_max = world.steps_for(max_s)
    for n in range(1, n_max + 1):
        world.step()
        resting = all(world.slower_than(b, scene.sleep_speed_m_s, scene.sleep_spin_rad_s) for b in body_ids)
        still = still + 1 if resting else 0
        if still >= scene.sleep_after_steps:
            if scene.sleep_at_rest:
                for b in body_ids:
                    world.put_to_sleep(b)
            return n
    return n_max


__all__ = ["settle", "settle_all", "speed_m_s"]
