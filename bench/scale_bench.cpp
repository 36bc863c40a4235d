// Issue 20 benchmarks (docs/scaling.md, docs/benchmarks.md): how loading, memory and training cost
// grow with the amount of data. The data is made on the fly from the ATC train split (one day):
// K copies, copy k with person ids + k·10⁸ and times + k days, written as plain CSV, gzip CSV and a
// .lhmpd cache. Prints one JSON object.
//   scale_bench [--copies 1,10] [--work DIR] [--repeats 3] [--epochs 1] [--mem-copies 100]
//               [--threads 2]
// Load rates: rows/s, median of the repeats after one warm-up read (the files are in the page
// cache: parsing, not the disk, is measured). Memory: peak RSS of a child process that streams the
// samples into the trainer (epochs 0: rows and indices, no training) minus its RSS before, per
// sample. Training: samples/s of `--epochs` epochs of the shipped ATC config (configs/atc/nemo.yaml
// network) on the K-copy cache, 1 and 2 data-parallel workers. --mem-copies: the largest size whose
// memory is measured from an in-memory source (no files).
// Evaluation (issue 37): `lhmp eval-nll` (the binary: --lhmp PATH, default the one built beside
// this bench) with the map --map (default the shipped full-day CLiFF-map) on the K-copy cache and
// CSV: its peak RSS (ru_maxrss of the process, file-backed pages of the mapped cache included,
// measured through a fresh copy of this program so that none of this process's memory counts) and
// its own data_load_s as rows/s (median of the repeats after one warm-up); "eval_nll" at the end:
// peak RSS per extra sample between the smallest and the largest K. --parts load,train,eval picks
// what runs (default all). --baseline-lhmp OLD: every eval-nll run on the cache is paired with one
// of OLD on the same file (the order alternating), so that the two are measured side by side under
// the same machine load; "cache_baseline" and "cache_speedup" (OLD's median data_load_s / this
// one's) are added. Every run's data_load_s, data_load_cpu_s and minor page faults are kept
// ("runs"), and the machine (CPU model, hardware threads, load averages at the start and the end).
// --help prints the options.

#include <fcntl.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "BenchUtil.hpp"
#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/viz/LinePlot.hpp"

using namespace lhmp;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
std::vector<int> parseList(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoi(item));
  return v;
}

constexpr std::int64_t kIdStride = 100000000;
constexpr double kDay = 86400.0;

VelocitySample copyOf(const VelocitySample& s, int k) {
  VelocitySample c = s;
  c.person_id += k * kIdStride;
  c.t_s += k * kDay;
  return c;
}

std::string line(const VelocitySample& s) {
  return formatNumber(s.t_s) + "," + std::to_string(s.person_id) + "," + formatNumber(s.x_m) + "," +
         formatNumber(s.y_m) + "," + formatNumber(s.speed_mps) + "," + formatNumber(s.heading_rad) +
         "\n";
}

// Rows/s of a read, median of `repeats` after one warm-up.
template <class F>
Json rate(std::size_t rows, int repeats, F&& read) {
  read();
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    read();
    t.push_back(since(t0));
  }
  const double m = median(t);
  return Json{{"rows", rows}, {"seconds_median", m}, {"rows_per_s", rows / m}};
}

long rssKb() {
  std::ifstream in("/proc/self/status");
  std::string l;
  while (std::getline(in, l))
    if (l.rfind("VmRSS:", 0) == 0) return std::stol(l.substr(6));
  return 0;
}

// Peak RSS growth [bytes] of a child running body (which returns the sample count).
Json childMemory(const std::function<std::size_t()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return Json();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    malloc_trim(0);  // the parent's freed heap would otherwise count as "before" and be reused
    const long before = rssKb();
    std::size_t n = 0;
    try {
      n = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
    }
    const long values[2] = {before, static_cast<long>(n)};
    if (write(fds[1], values, sizeof values) != sizeof values) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  long values[2] = {0, 0};
  if (read(fds[0], values, sizeof values) != sizeof values) values[1] = 0;
  close(fds[0]);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  const double peak = static_cast<double>(ru.ru_maxrss) * 1024.0;
  const double before = static_cast<double>(values[0]) * 1024.0;
  const double n = static_cast<double>(values[1]);
  return Json{{"samples", values[1]},
              {"peak_rss_bytes", peak},
              {"rss_before_bytes", before},
              {"bytes_per_sample", n > 0 ? (peak - before) / n : 0.0}};
}

// scale_bench --measure-rss OUT PROGRAM ARGS...: runs PROGRAM and writes its exit status and peak
// RSS [KiB] (ru_maxrss) to OUT. Run as a fresh process: a child forked from the big benchmark
// process would start with the benchmark's resident pages as its high-water mark.
int measureRss(char** argv) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDOUT_FILENO);
    execv(argv[3], argv + 3);
    std::fprintf(stderr, "scale_bench: cannot run %s: %s\n", argv[3], std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (wait4(pid, &status, 0, &ru) != pid) return 1;
  std::ofstream out(argv[2]);
  out << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << " " << ru.ru_maxrss << " "
      << ru.ru_minflt << "\n";
  return out ? 0 : 1;
}

struct ChildRun {
  int rc = -1;
  double peak_bytes = 0.0;
  long minor_faults = 0;
};

// Runs args (args[0] the program) through `scale_bench --measure-rss`: its exit status, peak RSS
// and minor page faults.
ChildRun peakRssOf(const std::string& self, const std::vector<std::string>& args,
                   const std::string& work) {
  const std::string out = work + "/rss.txt";
  std::vector<std::string> full = {self, "--measure-rss", out};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream in(out);
  ChildRun r;
  long kb = 0;
  if (!(in >> r.rc >> kb >> r.minor_faults)) return ChildRun{};
  r.peak_bytes = static_cast<double>(kb) * 1024.0;
  return r;
}

// `lhmp eval-nll` on one data file, for each binary of `lhmps` (the first is the one measured, a
// second the baseline): peak RSS and the JSON's data_load_s (falls back to load_s, map included,
// for a binary from before data_load_s), median of `repeats` after one warm-up of each. The
// binaries take turns on every repeat, the order alternating, so that they see the same load.
std::vector<Json> evalNll(const std::string& self, const std::vector<std::string>& lhmps,
                          const std::string& map, const std::string& data, std::size_t rows,
                          int repeats, int threads, const std::string& work) {
  const std::string json = work + "/eval.json";
  const std::size_t nb = lhmps.size();
  std::vector<std::vector<double>> load(nb), cpu(nb), peak(nb), score(nb), faults(nb);
  std::vector<Json> last(nb);
  for (int r = 0; r <= repeats; ++r) {
    for (std::size_t q = 0; q < nb; ++q) {
      const std::size_t b = r % 2 ? nb - 1 - q : q;
      const ChildRun run = peakRssOf(self,
                                     {lhmps[b], "eval-nll", "--quiet", "--map", map, "--data", data,
                                      "--json", json, "--threads", std::to_string(threads)},
                                     work);
      if (run.rc != 0) {
        std::cerr << "scale_bench: " << lhmps[b] << " eval-nll failed (status " << run.rc << ") on "
                  << data << "\n";
        return std::vector<Json>(nb, Json{{"error", "lhmp eval-nll failed"}});
      }
      std::ifstream in(json);
      last[b] = Json::parse(in);
      if (r == 0) continue;  // warm-up
      const Json& j = last[b];
      peak[b].push_back(run.peak_bytes);
      faults[b].push_back(static_cast<double>(run.minor_faults));
      load[b].push_back(j.contains("data_load_s") ? j.at("data_load_s").get<double>()
                                                  : j.at("load_s").get<double>());
      score[b].push_back(j.at("score_s").get<double>());
      if (j.contains("data_load_cpu_s")) cpu[b].push_back(j.at("data_load_cpu_s").get<double>());
    }
  }
  std::vector<Json> out;
  for (std::size_t b = 0; b < nb; ++b) {
    const double l = median(load[b]);
    Json cpu_json;  // absent for a binary from before data_load_cpu_s
    if (!cpu[b].empty())
      cpu_json = {{"data_load_cpu_s_median", median(cpu[b])},
                  {"data_rows_per_cpu_s", rows / median(cpu[b])}};
    const Json& j = last[b];
    out.push_back(Json{{"lhmp", lhmps[b]},
                       {"rows", rows},
                       {"cpu", cpu_json},
                       {"n", j.at("n")},
                       {"nll_mean", j.at("nll_mean")},
                       {"peak_rss_bytes_median", median(peak[b])},
                       {"peak_rss_bytes_max", *std::max_element(peak[b].begin(), peak[b].end())},
                       {"minor_faults_median", median(faults[b])},
                       {"load_key", j.contains("data_load_s") ? "data_load_s" : "load_s"},
                       {"data_load_s_median", l},
                       {"data_rows_per_s", rows / l},
                       {"score_s_median", median(score[b])},
                       {"runs",
                        {{"data_load_s", load[b]},
                         {"data_load_cpu_s", cpu[b]},
                         {"score_s", score[b]},
                         {"minor_faults", faults[b]}}}});
  }
  return out;
}

Json loadAverages() {
  std::ifstream la("/proc/loadavg");
  std::string l1, l5, l15;
  la >> l1 >> l5 >> l15;
  return Json{{"1min", l1}, {"5min", l5}, {"15min", l15}};
}

nemo::NemoConfig atcConfig(int threads, int epochs) {
  nemo::NemoConfig c;  // the defaults are the published ATC network (64×64×32, SIREN, J = 3)
  c.normalization.x_min = -60, c.normalization.x_max = 80;
  c.normalization.y_min = -40, c.normalization.y_max = 20;
  c.training.epochs = epochs;
  c.training.threads = threads;
  c.training.weight_decay = 0.01;
  return c;
}

}  // namespace

// scale_bench --plot RESULT.json OUT.png: cost against data size, log-log, from a run's JSON.
int plot(const std::string& in_path, const std::string& png) {
  std::ifstream in(in_path);
  const Json d = Json::parse(in);
  const double day = d.at("day_rows").get<double>();
  viz::PlotSeries csv{"parse CSV, one pass [s]", {}}, gz{"parse .csv.gz, one pass [s]", {}},
      cache{"read .lhmpd, one pass [s]", {}}, epoch{"train one epoch, 1 worker [s]", {}},
      epoch2{"train one epoch, 2 workers [s]", {}}, mem{"trainer data memory [GB]", {}};
  for (const auto& s : d.at("sizes")) {
    const double rows = day * s.at("copies").get<double>(), x = std::log10(rows);
    auto secs = [&](const char* k) {
      return std::log10(rows / s.at("load").at(k).at("rows_per_s").get<double>());
    };
    csv.points.push_back({x, secs("csv_stream")});
    if (s.at("load").contains("gz_stream")) gz.points.push_back({x, secs("gz_stream")});
    cache.points.push_back({x, secs("cache_stream")});
    epoch.points.push_back(
        {x, std::log10(rows /
                       s.at("train").at("workers_1").at("samples_per_s_median").get<double>())});
    epoch2.points.push_back(
        {x, std::log10(rows /
                       s.at("train").at("workers_2").at("samples_per_s_median").get<double>())});
    mem.points.push_back(
        {x,
         std::log10(rows * s.at("train").at("workers_1").at("data_bytes_per_sample").get<double>() /
                    1e9)});
  }
  if (d.contains("memory_in_memory_source")) {
    const auto& m = d.at("memory_in_memory_source");
    const double rows = m.at("samples").get<double>();
    mem.points.push_back(
        {std::log10(rows), std::log10(rows * m.at("bytes_per_sample").get<double>() / 1e9)});
  }
  viz::LinePlotOptions o;
  o.title = "lhmp: cost against data size (ATC day = 555 k rows; log10-log10)";
  o.x_label = "log10 rows";
  o.y_label = "log10 cost";
  o.include_origin = false;
  viz::saveLinePlot({csv, gz, cache, epoch, epoch2, mem}, o, png);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--plot") return plot(argv[2], argv[3]);
  if (argc >= 4 && std::string(argv[1]) == "--measure-rss") return measureRss(argv);
  std::vector<int> copies = {1, 10};
  std::string work = (fs::temp_directory_path() / "lhmp_scale_bench").string();
  int repeats = 3, epochs = 1, mem_copies = 100, threads = 2;
  std::string lhmp = LHMP_BENCH_LHMP,
              eval_map = std::string(LHMP_SOURCE_DIR) + "/data/atc/cliff_map_20121024_full_day.csv";
  std::string parts = "load,train,eval", baseline_lhmp;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << "scale_bench [--copies 1,10] [--work DIR] [--repeats 3] [--epochs 1]\n"
                   "            [--mem-copies 100] [--threads 2] [--parts load,train,eval]\n"
                   "            [--lhmp PATH] [--baseline-lhmp PATH] [--map MAP]\n"
                   "  Prints one JSON object (how loading, memory, training and eval-nll grow\n"
                   "  with K copies of the ATC train split); see the comment at the top of\n"
                   "  bench/scale_bench.cpp and docs/benchmarks.md.\n"
                   "scale_bench --plot RESULT.json OUT.png\n";
      return 0;
    }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--copies")
      copies = parseList(v);
    else if (a == "--work")
      work = v;
    else if (a == "--repeats")
      repeats = std::stoi(v);
    else if (a == "--epochs")
      epochs = std::stoi(v);
    else if (a == "--mem-copies")
      mem_copies = std::stoi(v);
    else if (a == "--threads")
      threads = std::stoi(v);
    else if (a == "--lhmp")
      lhmp = v;
    else if (a == "--map")
      eval_map = v;
    else if (a == "--parts")
      parts = v;
    else if (a == "--baseline-lhmp")
      baseline_lhmp = v;
    else {
      std::cerr << "scale_bench: unknown option " << a << "\n";
      return 2;
    }
  }
  const fs::path dir = fs::path(io::dataDir()) / "atc" / "trajectories_20121024_1hz";
  std::vector<std::string> day_files;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find("_train.csv.gz") != std::string::npos)
        day_files.push_back(e.path().string());
  std::sort(day_files.begin(), day_files.end());
  if (day_files.empty()) {
    std::cerr << "scale_bench: no ATC train split under " << dir << " (scripts/get-data)\n";
    return 77;
  }
  fs::create_directories(work);
  const bool do_load = parts.find("load") != std::string::npos,
             do_train = parts.find("train") != std::string::npos,
             do_eval = parts.find("eval") != std::string::npos;
  const std::string self = fs::canonical("/proc/self/exe").string();
  if (do_eval) lhmp = fs::absolute(lhmp).string();
  if (!baseline_lhmp.empty()) baseline_lhmp = fs::absolute(baseline_lhmp).string();
  io::DataOptions o;
  const Dataset day = io::loadDataset(day_files, o);
  Json out;
  out["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()},
                    {"cpu_model", lhmp::bench::cpuModel()}};
  out["machine"]["loadavg_1min_at_start"] = loadAverages().at("1min");
  out["machine"]["loadavg_at_start"] = loadAverages();
  out["day_rows"] = day.samples.size();
  Json sizes = Json::array();
  for (const int K : copies) {
    Json r{{"copies", K}};
    const std::string csv = work + "/atc_x" + std::to_string(K) + ".csv";
    const std::string gz = csv + ".gz";
    const std::string cache = work + "/atc_x" + std::to_string(K) + ".lhmpd";
    {
      std::ofstream f(csv, std::ios::binary);
      gzFile g = K <= 10 ? gzopen(gz.c_str(), "wb6") : nullptr;
      std::string buf;
      for (int k = 0; k < K; ++k) {
        for (const auto& s : day.samples) buf += line(copyOf(s, k));
        f << buf;
        if (g) gzwrite(g, buf.data(), static_cast<unsigned>(buf.size()));
        buf.clear();
      }
      if (g) gzclose(g);
    }
    const auto t_pack = Clock::now();
    io::packRecordings({csv}, o, cache);
    r["pack_seconds"] = since(t_pack);
    const std::size_t rows = day.samples.size() * K;
    r["csv_bytes"] = fs::file_size(csv);
    r["cache_bytes"] = fs::file_size(cache);
    io::DataOptions samples_only = o;
    samples_only.trajectories = false;
    double sink = 0;
    auto stream = [&](const std::string& f) {
      io::forEachSample({f}, o, [&](const VelocitySample* s, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) sink += s[i].x_m;
      });
    };
    if (do_load) {
      r["load"]["csv_stream"] = rate(rows, repeats, [&] { stream(csv); });
      r["load"]["csv_dataset"] = rate(rows, repeats, [&] { io::loadDataset({csv}, samples_only); });
      if (fs::exists(gz)) r["load"]["gz_stream"] = rate(rows, repeats, [&] { stream(gz); });
      r["load"]["cache_columns"] = rate(rows, repeats, [&] {
        const io::DataCache c(cache);
        const double* x = c.x_m();
        for (std::size_t i = 0; i < c.size(); ++i) sink += x[i];
      });
      r["load"]["cache_stream"] = rate(rows, repeats, [&] { stream(cache); });
      r["load"]["cache_dataset"] =
          rate(rows, repeats, [&] { io::loadDataset({cache}, samples_only); });
    }
    if (do_eval) {
      std::vector<std::string> bins = {lhmp};
      if (!baseline_lhmp.empty()) bins.push_back(baseline_lhmp);
      const auto e = evalNll(self, bins, eval_map, cache, rows, repeats, threads, work);
      r["eval_nll"]["cache"] = e[0];
      if (e.size() > 1) {
        r["eval_nll"]["cache_baseline"] = e[1];
        if (e[0].contains("data_load_s_median") && e[1].contains("data_load_s_median")) {
          Json sp{{"data_load_s", e[1].at("data_load_s_median").get<double>() /
                                      e[0].at("data_load_s_median").get<double>()},
                  {"same_n_and_nll",
                   e[0].at("n") == e[1].at("n") && e[0].at("nll_mean") == e[1].at("nll_mean")}};
          if (!e[0].at("cpu").is_null() && !e[1].at("cpu").is_null())
            sp["data_load_cpu_s"] = e[1].at("cpu").at("data_load_cpu_s_median").get<double>() /
                                    e[0].at("cpu").at("data_load_cpu_s_median").get<double>();
          r["eval_nll"]["cache_speedup"] = sp;
        }
      }
      r["eval_nll"]["csv"] = evalNll(self, {lhmp}, eval_map, csv, rows, 1, threads, work)[0];
    }
    if (do_train) {
      // Memory: the trainer's rows and indices from the streamed cache (epochs 0).
      r["memory_trainer_streaming"] = childMemory([&] {
        const nemo::SampleSource src = [&](const io::SampleChunkFn& fn) {
          io::forEachSample({cache}, o, fn);
        };
        nemo::trainStreaming(atcConfig(threads, 0), src);
        return rows;
      });
      r["memory_dataset_then_train"] = childMemory([&] {
        const Dataset d = io::loadDataset({cache}, samples_only);
        nemo::train(atcConfig(threads, 0), d.samples);
        return d.samples.size();
      });
      // Training throughput, one and two data-parallel workers.
      for (const int w : {1, 2}) {
        nemo::NemoConfig c = atcConfig(threads, epochs);
        c.training.data_parallel_workers = w;
        const nemo::SampleSource src = [&](const io::SampleChunkFn& fn) {
          io::forEachSample({cache}, o, fn);
        };
        const auto t0 = Clock::now();
        const nemo::TrainResult tr = nemo::trainStreaming(c, src);
        std::vector<double> sps;
        for (const auto& e : tr.history) sps.push_back(e.samples_per_s);
        r["train"]["workers_" + std::to_string(w)] = {
            {"epochs", epochs},
            {"samples_per_s_median", median(sps)},
            {"wall_s", since(t0)},
            {"best_validation_nll", tr.best_validation_nll},
            {"data_bytes_per_sample", tr.data_bytes_per_sample}};
      }
    }
    fs::remove(csv);
    fs::remove(gz);
    fs::remove(cache);
    r["sink"] = sink != 0;
    sizes.push_back(r);
    std::cerr << "scale_bench: " << K << "x done\n";
  }
  out["sizes"] = sizes;
  // eval-nll: peak RSS per extra sample between the smallest and the largest size.
  if (do_eval && sizes.size() >= 2) {
    const Json &a = sizes.front(), &b = sizes.back();
    Json e{{"copies", {a.at("copies"), b.at("copies")}}, {"lhmp", lhmp}, {"map", eval_map}};
    for (const char* src : {"cache", "csv"}) {
      const Json &ea = a.at("eval_nll").at(src), &eb = b.at("eval_nll").at(src);
      if (!ea.contains("rows") || !eb.contains("rows")) continue;
      const double extra = eb.at("rows").get<double>() - ea.at("rows").get<double>();
      e[src] = {
          {"peak_rss_bytes", {ea.at("peak_rss_bytes_median"), eb.at("peak_rss_bytes_median")}},
          {"bytes_per_extra_sample", (eb.at("peak_rss_bytes_median").get<double>() -
                                      ea.at("peak_rss_bytes_median").get<double>()) /
                                         extra},
          {"data_rows_per_s", {ea.at("data_rows_per_s"), eb.at("data_rows_per_s")}}};
    }
    out["eval_nll"] = e;
  }
  // The largest size: memory only, from an in-memory source (K copies of the day, no files).
  if (do_train && mem_copies > 0) {
    const std::size_t rows = day.samples.size() * mem_copies;
    out["memory_in_memory_source"] = childMemory([&] {
      const nemo::SampleSource src = [&](const io::SampleChunkFn& fn) {
        std::vector<VelocitySample> buf;
        for (int k = 0; k < mem_copies; ++k) {
          buf.clear();
          for (const auto& s : day.samples) buf.push_back(copyOf(s, k));
          fn(buf.data(), buf.size());
        }
      };
      nemo::trainStreaming(atcConfig(threads, 0), src);
      return rows;
    });
    out["memory_in_memory_source"]["copies"] = mem_copies;
  }
  out["machine"]["loadavg_at_end"] = loadAverages();
  std::cout << out.dump(2) << "\n";
  return 0;
}
