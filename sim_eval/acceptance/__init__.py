"""``python -m sim_eval.acceptance``: one short command that runs every real part once and says what works.

Steps (``steps.py``), each timed and reported as pass / fail / skip with its figures and, for anything
but pass, the reason and the change to make: the environment (torch and CUDA, SAPIEN's Vulkan, MuJoCo's
EGL, free disk), the VLM endpoint (``ars.preflight``'s checks, ARS on two episodes, the run's token
estimate), the policy (load, a few fine-tuning steps, save, reload) and the evaluation (two rollouts).
The table is printed and written as ``acceptance.json`` (``report.py``).
"""
