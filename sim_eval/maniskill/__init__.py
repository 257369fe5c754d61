"""ManiSkill 3 pick-and-place scene, scripted expert, fault injection and LeRobot demo data.

Importing this package loads no simulator; ``sim_eval.maniskill.scene`` registers
``ArsPickPlace-v1`` and ``sim_eval.maniskill.generate`` builds the datasets.
"""
