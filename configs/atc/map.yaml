# ATC shopping-centre walkable-area mask in ROS map_server form (DESIGN §10; PROVENANCE.md §2).
# The image path is relative to this file's folder: /work/main/configs/atc -> /work/shared/data/atc/maps.
# White = walkable tracked area (free), black = outside or obstacle. 2800 x 1200 px covering
# x -60..80 m, y -40..20 m.
image: ../../../shared/data/atc/maps/atc-occu-black.png
resolution: 0.05
origin: [-60.0, -40.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
