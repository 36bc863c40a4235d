# ATC shopping-centre walkable-area mask in ROS map_server form (docs/formats.md, docs/data.md).
# The image is found at the data location (${LHMP_DATA_DIR}, docs/data.md; scripts/get-data installs it).
# White = walkable tracked area (free), black = outside or obstacle. 2800 x 1200 px covering
# x -60..80 m, y -40..20 m.
image: ${LHMP_DATA_DIR}/atc/maps/atc-occu-black.png
resolution: 0.05
origin: [-60.0, -40.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
