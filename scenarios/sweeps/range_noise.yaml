# Range noise of the LMS-200, 1-sigma, from none to 5 cm (the default is 1 cm).
name: range_noise
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: sensor.range_sigma
    values: [0.0, 0.01, 0.02, 0.03, 0.05]
