// lhmp pack: reads recordings once and writes them as one binary data cache (.lhmpd;
// docs/formats.md "Data cache"), which every --data option then reads like a recording,
// memory-mapped, at tens of millions of rows per second.

#include <chrono>
#include <iostream>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {
namespace {

struct PackArgs {
  std::vector<std::string> files;
  std::string format = "atc";
  int sgan_frame_step = 10;
  double sgan_step_s = 0.4;
  std::string out;
  const CLI::Option* sgan_options[2] = {nullptr, nullptr};
};

void run(const PackArgs& a) {
  // A cache's samples keep the times they were packed with: the sgan options would be ignored
  // for it (a cache "re-packed" at another step came out byte for byte the same).
  for (const CLI::Option* opt : a.sgan_options)
    if (opt && opt->count() > 0)
      for (const auto& f : a.files)
        if (io::isDataCache(f))
          throw InvalidArgument(opt->get_name() + " applies when sgan files are packed; " + f +
                                " is a data cache (lhmp pack), whose times were set then");
  io::DataOptions o;
  o.format = io::parseDataFormat(a.format);
  o.sgan_frame_step = a.sgan_frame_step;
  o.sgan_step_s = a.sgan_step_s;
  const auto t0 = std::chrono::steady_clock::now();
  io::packRecordings(a.files, o, a.out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const io::DataCache cache(a.out);
  std::cout << "pack: " << cache.size() << " samples from " << a.files.size() << " file(s) in " << s
            << " s; written to " << a.out << "\n";
}

}  // namespace

void addPackCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pack",
      "Pack recordings into one binary data cache (.lhmpd) that every --data option reads like a "
      "recording, memory-mapped.\nExample: lhmp pack "
      "$LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz --out atc_train.lhmpd\n"
      "The samples are stored as read (velocities derived, headings wrapped), all of them: the "
      "selections (--persons, --bounds, --time-blocks) apply when the cache is read.");
  auto a = std::make_shared<PackArgs>();
  cmd->add_option("FILES", a->files, "Recording files (plain or .gz, or other .lhmpd caches)")
      ->required();
  cmd->add_option("--data-format", a->format, "atc (default) | sgan | csv");
  a->sgan_options[0] = addChecked(*cmd, "--sgan-frame-step", a->sgan_frame_step,
                                  "sgan: frame ids per annotation step (10)", Rule::atLeast(1));
  a->sgan_options[1] = addChecked(
      *cmd, "--sgan-step-s", a->sgan_step_s,
      "sgan: seconds per annotation step (0.4; t = frame * step_s / frame_step)", Rule::positive());
  outputFile(cmd->add_option("--out", a->out, "Cache file to write (atomically)"))->required();
  cmd->callback([a] { run(*a); });
}

}  // namespace lhmp::app
