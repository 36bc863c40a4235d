// lhmp compare-nll: paired comparison of two per-sample NLL files on the same samples.

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {
namespace {

// |NLL| above this is refused: differences stay below 2e100, their squares and sums (over up to
// 1e100 samples) finite, so every statistic in the JSON is a number.
constexpr double kMaxAbsNll = 1e100;

struct Row {
  double t, x, y, speed, heading, nll;
  std::size_t line;
};

std::vector<Row> readPerSample(const std::string& path) {
  io::LineReader r(path);
  std::string line;
  if (!r.next(line)) throw ParseError(path + ": empty file (expected a per-sample NLL CSV)");
  const auto header = io::splitFields(line, ",");
  const std::vector<std::string> want = {"t", "person_id", "x", "y", "speed", "heading", "nll"};
  if (header.size() != want.size() ||
      !std::equal(want.begin(), want.end(), header.begin(),
                  [](const std::string& a, std::string_view b) { return a == b; }))
    throw ParseError(io::where(path, 1) +
                     "header must be 't,person_id,x,y,speed,heading,nll' (from eval-nll "
                     "--per-sample)");
  std::vector<Row> rows;
  while (r.next(line)) {
    if (line.empty()) continue;
    const auto f = io::splitFields(line, ",");
    const auto ln = r.lineNumber();
    if (f.size() != 7)
      throw ParseError(io::where(path, ln) + "expected 7 fields, found " +
                       std::to_string(f.size()));
    Row row;
    row.t = io::parseFiniteDouble(f[0], path, ln, 1, "t");
    row.x = io::parseFiniteDouble(f[2], path, ln, 3, "x");
    row.y = io::parseFiniteDouble(f[3], path, ln, 4, "y");
    row.speed = io::parseFiniteDouble(f[4], path, ln, 5, "speed");
    row.heading = io::parseFiniteDouble(f[5], path, ln, 6, "heading");
    row.nll = io::parseFiniteDouble(f[6], path, ln, 7, "nll");
    if (!(std::abs(row.nll) <= kMaxAbsNll))
      throw ParseError(io::where(path, ln) + "field 7 (nll): " + std::string(f[6]) +
                       " is beyond +-1e100; the mean and variance of the differences would "
                       "overflow (eval-nll's NLLs are floored far inside this)");
    row.line = ln;
    rows.push_back(row);
  }
  return rows;
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

}  // namespace

void addCompareNllCommand(CLI::App& app) {
  auto ours = std::make_shared<std::string>();
  auto base = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "compare-nll", "Paired comparison of two per-sample NLL CSVs: d = NLL_baseline - NLL_ours");
  cmd->footer("Example:\n  lhmp compare-nll nemo.csv cliff.csv --json nemo_vs_cliff.json");
  cmd->add_option("OURS", *ours, "Per-sample CSV of our method (eval-nll --per-sample)")
      ->required();
  cmd->add_option("BASELINE", *base, "Per-sample CSV of the baseline")->required();
  outputFile(cmd->add_option("--json", *json, "Output JSON"))->required();
  cmd->callback([=] {
    const auto a = readPerSample(*ours);
    const auto b = readPerSample(*base);
    if (a.size() != b.size())
      throw InvalidArgument(*ours + " has " + std::to_string(a.size()) + " samples but " + *base +
                            " has " + std::to_string(b.size()) +
                            "; they must score the same samples");
    std::vector<double> na(a.size()), nb(b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!same(a[i].t, b[i].t) || !same(a[i].x, b[i].x) || !same(a[i].y, b[i].y) ||
          !same(a[i].speed, b[i].speed) || !same(a[i].heading, b[i].heading))
        throw InvalidArgument("samples differ: " + io::where(*ours, a[i].line) + "vs " +
                              io::where(*base, b[i].line) +
                              "rows must match on t, x, y, speed, heading");
      na[i] = a[i].nll;
      nb[i] = b[i].nll;
    }
    const auto c = eval::comparePaired(na, nb);
    for (const double v : {c.diff_mean, c.diff_std, c.ci95_low, c.ci95_high, c.p_value})
      if (!std::isfinite(v))
        throw InvalidArgument("compare-nll: a statistic of " + *ours + " vs " + *base +
                              " is not finite (" + io::formatDouble(v) + "); nothing written");
    nlohmann::json j = {{"n", c.n},
                        {"diff_mean", c.diff_mean},
                        {"diff_std", c.diff_std},
                        {"ci95_low", c.ci95_low},
                        {"ci95_high", c.ci95_high},
                        {"p_value", c.p_value},
                        {"ours", *ours},
                        {"baseline", *base}};
    writeJson(*json, j);
    std::cout << "n = " << c.n << ", mean(NLL_baseline - NLL_ours) = " << c.diff_mean << " [95% CI "
              << c.ci95_low << ", " << c.ci95_high << "], one-sided p = " << c.p_value << "\n";
  });
}

}  // namespace lhmp::app
