// nemo_head_dump MODEL POINTS_CSV OUT_CSV: the 6J head outputs of a NeMo model at query points,
// raw and after the output activations, for tests/nemo/torch_golden_test.py (the golden test of
// lhmp import-torch against PyTorch).
//
// POINTS_CSV: one "x,y,t" per line (no header). OUT_CSV: per point the 6J raw head values, then
// the 6J decoded values per component [weight, mu_rho, mu_theta, var_rho, var_theta, r], with 9
// significant digits (float32 round trip).

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Loss.hpp"
#include "lhmp/nemo/NemoMap.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " MODEL POINTS_CSV OUT_CSV\n";
    return 2;
  }
  try {
    const auto map = lhmp::nemo::loadNemoMap(argv[1], 1);
    std::ifstream in(argv[2]);
    if (!in) throw lhmp::IoError(std::string(argv[2]) + ": cannot open");
    std::vector<lhmp::QueryPoint> points;
    std::string line;
    std::size_t lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty()) continue;
      std::istringstream ss(line);
      lhmp::QueryPoint q;
      char c1 = 0, c2 = 0;
      if (!(ss >> q.x_m >> c1 >> q.y_m >> c2 >> q.t_s) || c1 != ',' || c2 != ',')
        throw lhmp::ParseError(std::string(argv[2]) + ":" + std::to_string(lineno) +
                               ": expected x,y,t");
      points.push_back(q);
    }
    const int J = map->model().network.components, D = 6 * J;
    const std::vector<float> out = map->headOutputs(points);
    std::FILE* f = std::fopen(argv[3], "w");
    if (!f) throw lhmp::IoError(std::string(argv[3]) + ": cannot write");
    std::vector<lhmp::nemo::ComponentParams> comps(J);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const float* o = out.data() + i * D;
      for (int k = 0; k < D; ++k) std::fprintf(f, k ? ",%.9g" : "%.9g", static_cast<double>(o[k]));
      lhmp::nemo::decodeComponents(o, J, comps.data());
      for (const auto& c : comps)
        std::fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", c.weight, c.mu_rho, c.mu_theta,
                     c.var_rho, c.var_theta, c.r);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  } catch (const lhmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
