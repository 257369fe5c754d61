# Settings for telemetry=lerobot:configs/real_robot/telemetry_lerobot.yaml (real_robot/telemetry/lerobot_source.py).
# robot: is decoded into a LeRobot RobotConfig (the fields of `lerobot-record --robot.*`). The keys below
# name the observation entries of YOUR cell that carry screwdriver torque and rotation: these are examples.
robot:
  type: so101_follower
  port: /dev/ttyACM0
torque_key: screwdriver.torque     # N·m
rotating_key: screwdriver.vel      # boolean, or a speed compared with rotating_above
rotating_above: 0.05
screw_key: null                    # observation key with the 0-based screw index, if the cell has one
hz: 30.0
images: true                       # log camera frames found in the observation into the trial's .rrd
