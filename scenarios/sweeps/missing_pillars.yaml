# Missing pillars (large rooms): the probability that a pillar is absent.
name: missing_pillars
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: mine.stress.missing_pillar
    values: [0.0, 0.15, 0.3]
