# A small mine that generates in about a second: 2 x 3 pillars, all realism on.
name: default
seed: 1
mine:
  rows: 2
  cols: 3
  pillar_width: 14.0
  pillar_length: 18.0
  entry_width: 5.5
  seam_height: 2.0
