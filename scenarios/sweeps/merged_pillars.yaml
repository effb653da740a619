# Merged pillars: the probability that a pillar is merged with its +x neighbour.
name: merged_pillars
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: mine.stress.merged_pillars
    values: [0.0, 0.15, 0.3]
