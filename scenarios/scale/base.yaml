# The base of the scale ladder: bruceton's pillars (18 x 24 m, 6 m entries, 2 m seam), all
# realism on, at any size. What a large mine needs:
# - training on two mines of bruceton's size (2 x 5 pillars), as a matcher is trained in
#   practice, and no in-sample protocol (its training compares every pair of the test mine);
# - retrieval before registration: each observation is aligned with its 8 nearest of its
#   degree by radius signature (k = 8 keeps every true match of bruceton, matcher/README.md);
# - no survey OctoMap.
name: scale_base
seed: 2006
mine:
  rows: 2
  cols: 5
  pillar_width: 18.0
  pillar_length: 24.0
  entry_width: 6.0
  seam_height: 2.0
robot:
  octomap_resolution: 0.0
matcher:
  robust_phi: true
  cv_missed_cost: 10.0
  in_sample: false
  training:
    mines: 2
    rows: 2
    cols: 5
  retrieval:
    k: 8
