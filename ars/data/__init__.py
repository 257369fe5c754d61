"""Data and curves: the types that cross package boundaries and how they are read.

- :mod:`ars.data.trajectory`: ``Trajectory`` (frames on demand, instruction, outcome, source) and
  ``EpisodeKey``.
- :mod:`ars.data.curve`: a progress curve at native frames (floats 0..1, optional integer points) and its
  dense linear interpolation.
- :mod:`ars.data.episode_score`: ``EpisodeScore``, what every scorer returns.
- :mod:`ars.data.progress_table` / :mod:`ars.data.candidate_table`: ``progress.parquet`` files and
  candidate curves to audit.
- :mod:`ars.data.lerobot_io`: LeRobotDataset v3 episodes as trajectories, with LeRobot's own classes
  (the only module of ``ars`` that imports lerobot, and only when a dataset is opened).

May import ``ars.common``. ``trajectory``, ``curve`` and ``episode_score`` are pure; the table modules
read and write parquet files; only ``lerobot_io`` touches LeRobot.
"""
