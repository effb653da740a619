# The base of the stress sweeps: 2 x 2 pillars (one X and four T junctions, 14 observations),
# all realism on, two training mines. Each sweep changes one thing, in the test mine and the
# training mines alike.
name: sweep_base
seed: 1
mine:
  rows: 2
  cols: 2
  pillar_width: 14.0
  pillar_length: 18.0
  entry_width: 5.5
  seam_height: 2.0
matcher:
  training:
    mines: 2
