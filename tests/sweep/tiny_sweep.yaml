# Two items, small enough for CTest: the distribution test runs them five ways.
name: tiny_noise
base: ../../scenarios/regression/tiny.yaml
seed: 5
seeds: 1
parameters:
  - key: sensor.range_sigma
    values: [0.0, 0.03]
