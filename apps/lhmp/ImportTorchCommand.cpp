// lhmp import-torch: converts a checkpoint of the official NeMo PyTorch code into our model file
// (docs/import-torch.md). The .pt is read by scripts/torch_to_lhmp.py under Debian's python3 with
// python3-torch (torch is never linked); the tensors are then mapped here by their key names.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/TorchImport.hpp"

#ifndef LHMP_TORCH_HELPER_SOURCE
#define LHMP_TORCH_HELPER_SOURCE ""
#endif

namespace lhmp::app {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHelperName = "torch_to_lhmp.py";
constexpr const char* kDefaultPython = "/usr/bin/python3";

// The helper: $LHMP_TORCH_HELPER, else beside the installed binary (../share/lhmp/), else the
// source tree this binary was built from.
std::string findHelper() {
  if (const char* env = std::getenv("LHMP_TORCH_HELPER"); env && *env) {
    if (!fs::is_regular_file(env))
      throw IoError(std::string("LHMP_TORCH_HELPER = ") + env + ": no such file");
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "lhmp" / kHelperName);
  if (*LHMP_TORCH_HELPER_SOURCE) candidates.emplace_back(LHMP_TORCH_HELPER_SOURCE);
  for (const auto& c : candidates)
    if (fs::is_regular_file(c)) return c.string();
  std::string tried;
  for (const auto& c : candidates) tried += "\n  " + c.string();
  throw IoError(std::string("cannot find the checkpoint reader ") + kHelperName +
                "; tried:" + tried + "\nset LHMP_TORCH_HELPER to its path");
}

// A temporary file beside the output, removed on scope exit.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& out) {
    fs::path dir = fs::path(out).parent_path();
    if (dir.empty()) dir = ".";
    std::string tmpl =
        (dir / ("." + fs::path(out).filename().string() + ".tensors.XXXXXX")).string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    const int fd = mkstemp(buf.data());
    if (fd < 0) throw IoError(tmpl + ": cannot create a temporary file: " + std::strerror(errno));
    close(fd);
    path = buf.data();
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
};

// Runs python helper checkpoint out; its stderr reaches the user. Returns the exit status.
int runHelper(const std::string& python, const std::string& helper, const std::string& checkpoint,
              const std::string& out) {
  std::vector<std::string> args = {python, helper, checkpoint, out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw IoError(std::string("cannot start ") + python + ": " + std::strerror(errno));
  if (pid == 0) {
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw IoError(std::string("waiting for ") + python + " failed");
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

struct Args {
  std::string checkpoint, config, out, python;
  std::vector<double> t_range;
};

void run(const Args& a) {
  if (fs::is_directory(a.checkpoint))
    throw IoError(a.checkpoint + ": is a directory, not a checkpoint file");
  if (!fs::is_regular_file(a.checkpoint)) throw IoError(a.checkpoint + ": no such file");
  nemo::NemoConfig cfg = nemo::loadNemoConfig(a.config);
  if (cfg.normalization.time_mode == nemo::TimeMode::kLinear) {
    if (a.t_range.size() != 2)
      throw InvalidArgument(a.config +
                            ": normalization.time_mode = linear needs --t-range T_MIN T_MAX (the "
                            "time range the checkpoint was trained with, in the data's time base)");
    // Named as the flag (the config's validation would say normalization.t_max = 5).
    if (!(std::isfinite(a.t_range[0]) && std::isfinite(a.t_range[1]) &&
          a.t_range[0] < a.t_range[1] && a.t_range[1] - a.t_range[0] <= 1e12))
      throw InvalidArgument("--t-range = " + formatNumber(a.t_range[0]) + " " +
                            formatNumber(a.t_range[1]) +
                            "; must be finite T_MIN < T_MAX, at most 1e12 s apart (the time range "
                            "the checkpoint was trained with)");
    cfg.normalization.t_min = a.t_range[0];
    cfg.normalization.t_max = a.t_range[1];
  } else if (!a.t_range.empty()) {
    throw InvalidArgument("--t-range is for normalization.time_mode = linear; " + a.config +
                          " has time_mode = " + nemo::toString(cfg.normalization.time_mode));
  }
  std::string python = a.python;
  if (python.empty()) {
    const char* env = std::getenv("LHMP_PYTHON");
    python = env && *env ? env : kDefaultPython;
  }
  if (access(python.c_str(), X_OK) != 0)
    throw IoError(python +
                  ": no such Python interpreter; import-torch needs Debian's python3 with "
                  "python3-torch (scripts/setup-deps), or --python / LHMP_PYTHON naming one that "
                  "has torch");
  const std::string helper = findHelper();
  TempFile tensors(a.out);
  const int rc = runHelper(python, helper, a.checkpoint, tensors.path);
  if (rc == 3)
    throw IoError(python +
                  " has no torch: install Debian's python3-torch (scripts/setup-deps) "
                  "or name another interpreter with --python / LHMP_PYTHON");
  if (rc == 127) throw IoError("cannot run " + python);
  if (rc != 0)
    throw ParseError(a.checkpoint + ": the checkpoint reader failed (" + python + " " + helper +
                     ", exit status " + std::to_string(rc) +
                     "; its own message, if it printed one, is above)");
  const nemo::TensorFile tf = nemo::readTensorFile(tensors.path);
  nemo::NemoModel model = nemo::importOfficialStateDict(tf, cfg, a.checkpoint);
  nemo::saveModel(a.out, model);
  std::cout << "imported " << nemo::toString(nemo::officialModelFor(cfg.network)) << " ("
            << tf.tensors.size() << " tensors, " << model.params.size() << " parameters"
            << (tf.container.empty() ? std::string() : ", state_dict under '" + tf.container + "'")
            << ") from " << a.checkpoint << "\nwrote " << a.out << "\n";
  if (cfg.normalization.time_mode == nemo::TimeMode::kDay && cfg.normalization.utc_offset_s != 0)
    info() << "import-torch: note: normalization.utc_offset_s = "
           << io::formatDouble(cfg.normalization.utc_offset_s)
           << "; the official code takes the time of day of UTC seconds (offset 0)\n";
}

}  // namespace

void addImportTorchCommand(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "import-torch", "Convert an official NeMo PyTorch checkpoint (state_dict) into a model file");
  cmd->footer(
      "Supported: MoDGMMSirenHybridModel, MoDGMMSirenHybridModel_v2 (ETH/UCY), "
      "MoDGMMFeatureTimeModel, MoDGMMFeatureFFModel, MoDGMMFeatureModel (static; "
      "configs/atc/nemo_feature_static.yaml) (docs/import-torch.md).\n"
      "Example:\n  lhmp import-torch --checkpoint models/distri_gmm_siren_v2/best.pt \\\n"
      "    --config configs/atc/nemo.yaml --out nemo_official.nemo");
  cmd->add_option("--checkpoint", a->checkpoint,
                  "PyTorch checkpoint (.pt): a state_dict, or a dict holding one")
      ->required();
  cmd->add_option("--config", a->config,
                  "NeMo YAML giving the architecture (sizes, time encoding) and normalisation")
      ->required();
  outputFile(cmd->add_option("--out", a->out, "Model file to write (atomically)"))->required();
  cmd->add_option("--t-range", a->t_range,
                  "T_MIN T_MAX of linear time (time_mode linear only), as the official config's "
                  "time range")
      ->expected(2);
  cmd->add_option("--python", a->python,
                  "Python with torch (default: $LHMP_PYTHON, else /usr/bin/python3)");
  cmd->callback([a] { run(*a); });
}

}  // namespace lhmp::app
