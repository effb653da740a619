# Roof falls: the probability that a corridor segment is blocked (kept only while the mine
# stays connected), which changes junction degrees and removes loops.
name: roof_falls
base: base.yaml
seed: 1
seeds: 2
parameters:
  - key: mine.stress.roof_fall
    values: [0.0, 0.1, 0.2, 0.3]
