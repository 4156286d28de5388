"""Capture: the simulated cell, the only holder of simulator state.

Takes ``scene`` settings and a seeded ``numpy.random.Generator``; gives a
:class:`~pipeline.sim.world.World` (one PyBullet client: table, light, mounted camera) whose
``capture(model)`` returns an :class:`~pipeline.camera.RGBDFrame`. :mod:`.table` draws the
table-top prints, :mod:`.video` records a run, :mod:`.quiet` silences PyBullet's console output.
"""
