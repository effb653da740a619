# Regression: the smallest mine with a loop, 1 x 2 pillars (6 observations); one training mine.
name: tiny
seed: 3
mine:
  rows: 1
  cols: 2
  pillar_width: 12.0
  pillar_length: 14.0
  entry_width: 5.5
matcher:
  training:
    mines: 1
