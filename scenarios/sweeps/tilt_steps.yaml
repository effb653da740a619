# Fewer and more tilt steps of the 3D sweep: the tilt increment, from 0.25 deg (240 scan
# lines over the 60 deg sweep) to 4 deg (15 lines); the default is 0.5 deg.
name: tilt_steps
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: sensor.tilt_step_deg
    values: [0.25, 0.5, 1.0, 2.0, 4.0]
