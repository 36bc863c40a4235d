// Example 4: plan a robot path through the ATC mall that goes with the flow of people, and compare
// it with the shortest path (docs/planner.md).
//
//   build/examples/04_plan_with_the_flow OCCUPANCY MAP paths.csv
//   with OCCUPANCY = data/atc/map.yaml and MAP = data/atc/cliff_map_20121024_full_day.csv
//
// The planner (RRT* on Reeds–Shepp curves, OMPL) minimises w_d · length + w_c · ∫ c_mod ds, where
// the upstream cost c_mod is high when the robot moves against the velocities the map of dynamics
// expects there. The same planner with w_c = 0 gives the shortest path, so the two differ only by
// the flow term.

#include <ompl/util/Console.h>

#include <cstdio>
#include <iostream>
#include <string>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/Planner.hpp"

namespace pl = lhmp::planner;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " OCCUPANCY_YAML MAP_FILE OUT_CSV\n";
    return 2;
  }
  try {
    // 1. The occupancy map (map_server YAML + image: white = walkable) and the map of dynamics.
    const auto occupancy = lhmp::occupancy::OccupancyMap::load(argv[1]);
    const auto map = lhmp::io::loadMap(argv[2]);

    // 2. The planner: the shipped defaults (configs/atc/plan.yaml: upstream cost, w_c = 0.5, a
    //    0.3 m robot), fewer iterations to keep the example quick. It inflates the occupancy by the
    //    robot radius and tabulates the flow cost once per query time.
    pl::PlannerOptions options;
    options.iterations = 1500;
    const pl::FlowPlanner planner(occupancy, map, options);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's progress lines off

    // 3. One query: across the mall from west to east at 17:00 JST (start/goal [m], yaw [rad]).
    pl::PlanRequest request;
    request.start = {-23.0, 1.0, 0.0};
    request.goal = {41.0, -17.0, 0.0};
    request.time_s = 1351065600.0;
    const pl::PlanResult flow = planner.plan(request);
    request.w_c = 0.0;  // the same planner and seed without the flow term: the shortest path
    const pl::PlanResult shortest = planner.plan(request);

    // 4. Compare: length, the flow cost both paths incur (∫ c_mod ds, unweighted) and the share of
    //    the length that goes against the map's dominant direction.
    auto report = [](const char* name, const pl::PlanResult& r) {
      std::printf("%-9s %s: length %.1f m, flow cost %.2f, against the flow %.0f %%, %.2f s\n",
                  name, r.solved ? "solved" : r.status.c_str(), r.length_m, r.mod_cost,
                  100.0 * r.against_flow_fraction, r.time_s);
    };
    report("flow", flow);
    report("shortest", shortest);

    // 5. Save both paths (x, y, yaw every output_step_m) for plotting; written atomically.
    std::string csv = "path,x,y,yaw\n";
    char line[128];
    for (const auto& [name, r] : {std::pair{"flow", &flow}, std::pair{"shortest", &shortest}})
      for (const auto& p : r->path) {
        std::snprintf(line, sizeof line, "%s,%.3f,%.3f,%.4f\n", name, p.x_m, p.y_m, p.yaw_rad);
        csv += line;
      }
    lhmp::io::writeFileAtomically(argv[3], csv);
    std::printf("wrote %zu + %zu path states to %s\n", flow.path.size(), shortest.path.size(),
                argv[3]);
    if (!flow.solved || !shortest.solved) return 1;
  } catch (const lhmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
