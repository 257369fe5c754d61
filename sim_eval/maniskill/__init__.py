"""ManiSkill 3: the embedded pick-and-place scene family and everything measured in it.

- the scene (``scene``, ``objects``, ``appearance``, ``success``), the end-effector controller and scripted
  expert (``ee_control``, ``plan``, ``expert``), faults and the benchmark's behaviour mix (``faults``,
  ``fault_mix``), episode simulation and recording (``rollout``, ``recording``, ``episode_record``);
- banks of held-out states (``banks``: reading and checking them, and the version of the generator they
  are drawn under); the datasets themselves are made by ``sim_eval.datagen``;
- evaluation: ``policy_rollout`` and ``checkpoint_eval`` (a checkpoint on a list of states, per-episode
  journal) and ``stage`` (the evaluate stage with ``eval.kind=maniskill``).

Importing this package loads no simulator; ``sim_eval.maniskill.scene`` registers ``ArsPickPlace-v1``.
May import ``ars`` and ``policy``.
"""
