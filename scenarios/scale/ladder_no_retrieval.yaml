# The two lower rungs of ladder.yaml without retrieval (every pair within the radius threshold is
# aligned, N^2): the baseline the retrieval stage is measured against.
name: scale_ladder_no_retrieval
base: base.yaml
seed: 1
seeds: 1
zip: true
set:
  matcher.retrieval.k: 0
parameters:
  - key: mine.rows
    values: [2, 6]
  - key: mine.cols
    values: [5, 7]
