# The paper's data set (Silver et al., Sec. 4.1): 2 x 5 pillars inside a boundary rib give
# 10 degree-3 and 4 degree-4 junctions (46 junction/corridor observations). Pittsburgh-seam
# dimensions: ~6 m entries, ~2 m seam, pillars of 18 x 24 m.
name: bruceton
seed: 2006
mine:
  rows: 2
  cols: 5
  pillar_width: 18.0
  pillar_length: 24.0
  entry_width: 6.0
  seam_height: 2.0
  crosscut_angle_deg: 90.0
# Held out, the paper's rules (Phi from means and standard deviations, P >= 0.1) keep 43
# incorrect pairs on this mine. The few correct training matches that detection or alignment
# put far off widen the moments' Gaussians; by median and MAD they do not. The acceptance
# threshold is then learnt by cross-validation over the training mines instead of fixed at 0.1
# (a missed correct match costs 10 kept incorrect ones). Measured: matcher/README.md.
matcher:
  robust_phi: true
  cv_missed_cost: 10.0
