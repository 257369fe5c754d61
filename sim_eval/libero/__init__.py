"""LIBERO (robosuite/MuJoCo) through LeRobot's environment: suites as data (``suites``), the offline
runtime set-up (``runtime``), the run settings (``settings``), checkpoint evaluation (``evaluate``), goal
predicates for privileged progress (``goal_probe``; collection itself is ``sim_eval.datagen.libero_collect``),
the evaluate stage with
``eval.kind=libero`` (``stage``) and the sweep over training runs (``sweep``). May import ``ars`` and
``policy``; ``stage`` and ``sweep`` share ``sim_eval.run_files``, not each other.
"""
