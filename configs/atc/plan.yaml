# Flow-aware planning on the ATC map (lhmp plan --config; docs/planner.md). Absent keys keep the
# defaults of lhmp::planner::PlannerOptions; unknown keys are errors.
state_space: reeds_shepp      # reeds_shepp | r2
turning_radius_m: 0.5         # as published (Swaminathan et al. 2022)
# astar_refine (issue #36): the guide path's A* refined by a local optimiser over the same objective,
# the fastest option within 3 % of RRT* at 20 000 iterations (docs/benchmarks/planner.md). RRT* as
# before: planner: rrtstar (iterations, sampler: guide_path).
planner: astar_refine         # astar_refine | rrtstar | informed_rrtstar | bitstar | abitstar
iterations: 5000              # RRT*/BIT*: iteration-terminated (reproducible); 0 = no iteration limit
time_limit_s: 0               # wall-clock limit; 0 = none
range_m: 3.0                  # longest tree edge
goal_bias: 0.05
rewire_factor: 1.1
k_nearest: false              # neighbours by the RRT* radius capped at range_m
robot_radius_m: 0.3           # occupancy inflation
collision_resolution_m: 0.05  # = the map's pixel
seed: 42
output_step_m: 0.1
# Cost and weight chosen by the sweep of docs/results/planner.md (experiments/planner_sweep.py on
# plan_pairs.yaml + the demo pair): upstream at w_c 0.5 reduced the against-flow share on every
# tuning case (mean -38 %) at +1.8 % length; DTC at v_max 0.5 m/s hardly moves it.
cost: upstream                # dtc | upstream | intensity
dtc_trust: none               # dtc only: none | pq (p·q) | intensity
w_c: 0.5                      # MoD weight (length-weighted; 0 = plain shortest path)
w_d: 1.0
w_q: 1.0
v_max_mps: 0.5                # robot speed, as published
dtc_cap: 10.0
cost_resolution_m: 0.2
time_mode: fixed              # fixed (query at T) | straight_line (T + distance from start / v_max)
cost_cache_m: 0.25            # MoD cost table cell (0 = query the map on every piece)
cost_cache_heading_bins: 64
threads: 0                    # for the cost table; 0 = all cores
sampler: guide_path           # uniform | guide_path (RRT* samples near a grid-search guide path)
sampler_bias: 0.5             # share of samples near the guide path
guide_cell_m: 0.5             # grid of the guide path's A* search
guide_sigma_m: 1.0            # spread of the samples around the guide path
refine_span_m: 6.0            # astar_refine: longest shortcut over the guide's nodes
refine_step_m: 0.4            # astar_refine: first descent step (halved every round)
refine_rounds: 4
# Prediction-aware planning (lhmp plan --people; docs/planner.md, People). Chosen on validation
# (experiments/planner_people_tune.py: train-side persons subsampled to the test split's density,
# other planning times than the replay's, the tuning pairs only): weight 100 at radius 2 m and
# horizon 90 s reduced close encounters most (44 -> 27) at +2.0 % traversal (docs/results/planner.md).
people:
  weight: 100.0               # w_p: a metre where all of a person's rollouts meet the robot = 100 m of path
  radius_m: 2.0               # kernel radius of each person's rollout density (> the 1 m encounter)
  horizon_s: 90.0             # predict people this far ahead of T (a path takes ~80 s at 0.5 m/s)
