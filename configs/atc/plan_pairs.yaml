# Start/goal pairs across the ATC mall for `experiments/planner_atc.py` (positions in the map frame [m],
# yaw [rad]; time in epoch seconds: 1351065600 = 2012-10-24 17:00 JST, 1351051200 = 13:00 JST).
# Points lie on the busiest 1 m cells of the 15:00 trajectories, all in the walkable mask.
pairs:
  - {name: west_to_east,    start: [-23.0, 1.0, 0.0],    goal: [41.0, -17.0, 0.0],  time: 1351065600}
  - {name: east_to_west,    start: [41.0, -17.0, 3.1416], goal: [-23.0, 1.0, 3.1416], time: 1351065600}
  - {name: north_to_centre, start: [10.0, 0.0, -1.5708], goal: [-4.0, -11.0, 3.1416], time: 1351065600}
  - {name: centre_to_east,  start: [-4.0, -11.0, 0.0],  goal: [24.0, -14.0, 0.0],    time: 1351065600}
  - {name: east_to_centre,  start: [24.0, -14.0, 3.1416], goal: [-4.0, -11.0, 3.1416], time: 1351065600}
  - {name: centre_to_west,  start: [12.0, -8.0, 3.1416], goal: [-23.0, 1.0, 3.1416],  time: 1351051200}
