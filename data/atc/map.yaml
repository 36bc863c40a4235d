# ATC walkable-area mask at 0.2 m/px (ROS map_server form), shipped for the demo and tests.
# atc_walkable_0.2m.png is atc/maps/atc-occu-black.png of the data location (2800 x 1200 at 0.05 m/px)
# reduced 4x by area averaging and thresholded at 50 %: white = walkable, black = outside/obstacle.
image: atc_walkable_0.2m.png
resolution: 0.2
origin: [-60.0, -40.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
