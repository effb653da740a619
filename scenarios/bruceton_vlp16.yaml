# The bruceton mine (scenarios/bruceton.yaml: the paper's 2 x 5 pillars, seed 2006) surveyed
# the way a SubT robot does it: one Velodyne VLP-16 on a mast, scanning while the vehicle drives
# the tour without stopping. Each node observation is made as the vehicle passes the
# junction: the 2D local map from the beams within robot.lidar.slice_elevation_deg of level,
# the 3D cloud from the rotations within robot.lidar.cloud_radius of the pass, de-skewed and
# accumulated with odometry (robot/README.md). Everything else is bruceton's, so the run
# compares with the LMS-200 one (README.md, "Spinning lidars on the move").
name: bruceton_vlp16
seed: 2006
mine:
  rows: 2
  cols: 5
  pillar_width: 18.0
  pillar_length: 24.0
  entry_width: 6.0
  seam_height: 2.0
  crosscut_angle_deg: 90.0
sensors:
  - {model: vlp16, mount: {x: 0.0, y: 0.0, z: 1.2, yaw_deg: 0.0}}
robot:
  drive_through: true
matcher:
  robust_phi: true
  cv_missed_cost: 10.0
