"""The labelled grasp dataset: scenes labelled by executing candidate grasps in physics
(:mod:`.scene`), written in a Jacquard-like layout (:mod:`.writer`), and read back (:mod:`.reader`)."""

from .reader import DatasetScene, LabelledGrasp, read_dataset, read_jacquard_grasps, read_scene

__all__ = ["DatasetScene", "LabelledGrasp", "read_dataset", "read_jacquard_grasps", "read_scene"]
