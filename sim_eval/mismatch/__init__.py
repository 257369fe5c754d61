"""The semantic-mismatch benchmark (`sec:semantic-mismatch`, `app:semantic-mismatch-details`): ManiSkill
pick-and-place videos of one of two visible objects, each paired with its correct instruction and a
mismatch instruction naming the other object, and the evaluation of any scorer on it. Generation uses the
ManiSkill scene of ``sim_eval.maniskill``; evaluation scores through ``ars.scoring`` and ``ars.metrics``."""
