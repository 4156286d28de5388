"""Demonstrations for robot learning: the expert cycle recorded as episodes (:mod:`.recorder`, the
cameras of :mod:`.cameras`), written as a LeRobot v3.0 dataset without torch (:mod:`.lerobot_writer`,
the tables of :mod:`.lerobot_tables`) and read back (:mod:`.lerobot_reader`)."""
