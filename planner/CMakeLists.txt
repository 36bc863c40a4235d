# planner: see issues
