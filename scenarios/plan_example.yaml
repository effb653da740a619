# A panel read from a mine-map file (scenarios/plans/example_panel.geojson): three entries and
# four crosscuts as centre lines on the layer `corridors_6` (6 m wide) and a butt entry 5 m
# wide (`corridors_5`) off the east crosscut that ends in a dead end, in projected
# coordinates that are moved to a local origin when read.
name: plan_example
seed: 7
mine:
  plan:
    file: plans/example_panel.geojson
