# The mapper on uniform pillars (every junction of a degree looks alike, so the matcher's
# false positives pile up): how many hypotheses K it must keep to end with the true map.
name: mapper_k
base: base.yaml
seed: 1
seeds: 3
set:
  mine.uniform: true
parameters:
  - key: mapper.max_hypotheses
    values: [1, 3, 10, 100]
