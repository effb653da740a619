# The scale ladder: the same mine at about 14, 50, 200 and 1,000 junctions (rows x cols
# pillars give (rows + 1)(cols + 1) - 4 junctions), one seed each, run end to end:
#   mineloop sweep scenarios/scale/ladder.yaml -o out/scale --jobs 1
#   python3 results/plot_scaling.py out/scale          (scripts/scale-ladder does both)
# --jobs 1: one rung at a time, so that each rung's wall times and peak memory are its own.
name: scale_ladder
base: base.yaml
seed: 1
seeds: 1
zip: true
parameters:
  - key: mine.rows
    values: [2, 6, 13, 31]
  - key: mine.cols
    values: [5, 7, 14, 31]
