"""LIBERO (robosuite/MuJoCo) through LeRobot's environment: suites as data (``suites``), the offline
runtime set-up (``runtime``), checkpoint evaluation (``evaluate``), offline data collection with goal
predicates for privileged progress (``collect``, ``goal_probe``), the evaluate stage with
``eval.kind=libero`` (``stage``) and the sweep over training runs (``sweep``). May import ``ars`` and
``policy``; ``stage`` and ``sweep`` share ``sim_eval.run_files``, not each other.
"""
