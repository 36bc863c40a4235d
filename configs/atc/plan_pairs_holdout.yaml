# Held-out start/goal/time cases on the ATC map (issue #15): NOT used to choose any default. The
# sweep chose the shipped configs/atc/plan.yaml on configs/atc/plan_pairs.yaml and the demo pair;
# these cases only check that the choice carries over (docs/results/planner.md). Other points,
# other directions and other hours than the tuning cases (time in epoch seconds: 1351040400 =
# 2012-10-24 10:00 JST, 1351047600 = 12:00, 1351058400 = 15:00, 1351072800 = 19:00).
pairs:
  - {name: h_centre_to_east_10h, start: [-2.0, -12.0, 0.0],      goal: [35.0, -16.0, 0.0],     time: 1351040400}
  - {name: h_east_to_centre_12h, start: [30.0, -15.0, 3.1416], goal: [-2.0, -12.0, 3.1416], time: 1351047600}
  - {name: h_west_to_centre_15h, start: [-20.0, 0.0, 0.0],     goal: [8.0, -9.0, 0.0],        time: 1351058400}
  - {name: h_centre_to_west_19h, start: [8.0, -9.0, 3.1416],    goal: [-20.0, 0.0, 3.1416],   time: 1351072800}
  - {name: h_north_to_east_15h,  start: [10.0, 0.0, -1.5708],  goal: [30.0, -15.0, 0.0],     time: 1351058400}
  - {name: h_east_to_north_19h,  start: [35.0, -16.0, 3.1416], goal: [10.0, -1.0, 1.5708],   time: 1351072800}
