# Sliver pillars: the probability that a pillar is a 2 m thin sliver.
name: sliver_pillars
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: mine.stress.sliver_pillar
    values: [0.0, 0.25, 0.5]
