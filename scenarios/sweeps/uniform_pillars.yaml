# Uniform pillars: no variation of size, position or rotation, no roughness and no clutter, so
# every junction of a degree looks alike.
name: uniform_pillars
base: base.yaml
seed: 1
seeds: 3
parameters:
  - key: mine.uniform
    values: [false, true]
