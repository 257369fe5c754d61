# Telemetry limits per task for automatic timeouts (real_robot/telemetry/screw_monitor.py).
# A trial times out when one screw is turned for longer than max_rotation_s, or the end-effector torque
# magnitude passes max_torque_nm (or, if set, the trial runs past max_trial_s). The paper
# (app:realrobot-details) names the monitored signals but not their values: the numbers below are
# placeholders. Measure them on your cell (screwdriver, screw type, panel) before logging real trials.
tasks:
  screw_fastening:
    n_screws: 3
    max_rotation_s: 8.0     # seconds of rotation on one screw
    max_torque_nm: 3.0      # N·m
    max_trial_s: null       # seconds for the whole trial; null = no limit
    screw_gap_s: 0.5        # a pause this long starts the next screw when the source has no screw index
