# Regression: 2 x 2 pillars (one X and four T junctions), all realism on; two training mines.
name: grid2x2
seed: 11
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
