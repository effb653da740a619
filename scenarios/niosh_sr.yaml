# The NIOSH Safety Research coal mine at Bruceton (the paper's "Bruceton Research Mine"), the
# SR course of DARPA's SubT Tunnel Circuit, traced from DARPA's published map
# (scenarios/plans/README.md): corridors 5 m wide (the map gives no widths; the Pittsburgh
# seam's entries are 5 to 6 m), a 2 m seam.
name: niosh_sr
seed: 2019
mine:
  seam_height: 2.0
  plan:
    file: plans/niosh_sr.geojson
    corridor_width: 5.0
