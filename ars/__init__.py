"""Progress estimation and chunk curation.

The pure core (curves, curation rules, privileged progress, metrics) imports neither torch nor lerobot;
LeRobot dataset access lives in :mod:`ars.lerobot_io` only.
"""
