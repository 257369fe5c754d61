"""Real-robot evaluation: the trial protocol, a durable trial store, and summaries with significance tests.

The operator logs trials at the cell (``python -m real_robot session start ...``), scripts use
``python -m real_robot log ...``, and an engineer compares configurations afterwards
(``python -m real_robot summary ...``). Pure logic lives in ``records``, ``protocol``, ``schedule``,
``stats``, ``summary`` and ``telemetry.screw_monitor``; disk, database, terminal and robot in the rest.
Neither torch nor lerobot is imported here (the LeRobot telemetry feed imports lerobot when built). Of the
rest of the project it imports only the utilities in ``ars.common`` (``tests/test_layers.py`` checks it).
"""
