# Odometry drift: the yaw gyro's constant bias (1-sigma, drawn once per survey), from none to
# 10x the default 0.0005 rad/s. It bends the 2D local map built while driving to each node.
name: odometry_drift
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: robot.odometry.gyro_bias
    values: [0.0, 0.0005, 0.002, 0.005]
