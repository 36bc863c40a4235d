// NeMo benchmarks: training throughput (samples/s, GFLOP/s, where the time goes, the cost of
// training.ema_decay) and query throughput/latency of the published ATC model, one network and a
// seed ensemble of five. Prints one JSON object.
//   nemo_bench [--samples N] [--queries N]
// Synthetic inputs with the ATC shapes (positions inside the bounds, times over one day); the
// arithmetic does not depend on the values. Medians over repetitions after a warm-up.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/Loss.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Trainer.hpp"

using namespace lhmp;
using namespace lhmp::nemo;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<VelocitySample> synthetic(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-60, 80), uy(-40, 20), ut(0, 86400), us(0, 2),
      uh(0, 6.283);
  std::vector<VelocitySample> s(n);
  for (std::size_t i = 0; i < n; ++i)
    s[i] = {1351036800.0 + ut(rng),
            static_cast<std::int64_t>(i / 50),
            ux(rng),
            uy(rng),
            us(rng),
            uh(rng)};
  return s;
}

// Multiply-adds per sample of the forward pass of the SIREN/FiLM model (the GEMM part).
double forwardMacs(const ParamLayout& L) {
  auto m = [](const LinearSlot& s) { return static_cast<double>(s.out) * s.in; };
  return m(L.sp1) + m(L.sp2) + m(L.siren1) + m(L.siren2) + m(L.film) + m(L.head);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n_train = 100000, n_query = 1000000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--samples")) n_train = std::strtoull(argv[i + 1], nullptr, 10);
    if (!std::strcmp(argv[i], "--queries")) n_query = std::strtoull(argv[i + 1], nullptr, 10);
  }
  nlohmann::json out;
  out["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
  const NemoConfig base;  // the published ATC model
  const Network<float> net(base.network);
  const ParamLayout& L = net.layout();
  const double macs = forwardMacs(L);
  // Backward: two GEMMs per layer (weights and inputs; the first layer's input gradient only
  // feeds the grid), so about 2× the forward.
  const double flop_per_sample = 2.0 * macs * 3.0;
  out["model"] = {{"params", net.numParams()},
                  {"forward_macs_per_sample", macs},
                  {"train_flop_per_sample_estimate", flop_per_sample}};

  // --- Where the time goes: one thread, batch 256 ---------------------------------------------
  {
    const int B = 256;
    AlignedFloats params(net.numParams()), grad(net.numParams()), d_out(18 * B);
    std::mt19937_64 rng(1);
    net.initialise(params.data(), rng);
    std::vector<float> x(B), y(B), tau(B), sp(B), hd(B);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < B; ++i)
      x[i] = u(rng), y[i] = u(rng), tau[i] = 0.5f * (u(rng) + 1), sp[i] = 1, hd[i] = 1;
    Network<float>::Workspace ws;
    Network<float>::Batch bt{x.data(), y.data(), B, tau.data(), B, nullptr, nullptr};
    std::vector<double> tf, tl, tb, ta, te;
    AlignedFloats m(net.numParams()), v(net.numParams()), avg(params);
    for (int rep = 0; rep < 200; ++rep) {
      const auto t0 = Clock::now();
      net.forward(params.data(), bt, ws);
      const auto t1 = Clock::now();
      for (int i = 0; i < B; ++i)
        mixtureNll<float>(ws.out.col(i).data(), 3, sp[i], hd[i], d_out.data() + 18 * i, 1.f / B);
      const auto t2 = Clock::now();
      std::fill(grad.begin(), grad.end(), 0.f);
      net.backward(params.data(), bt, ws, d_out.data(), grad.data());
      const auto t3 = Clock::now();
      {  // as the trainer: vectorised Eigen array expressions
        using Arr = Eigen::Map<Eigen::ArrayXf>;
        const Eigen::Index n = static_cast<Eigen::Index>(params.size());
        Arr g(grad.data(), n), mm(m.data(), n), vv(v.data(), n), p(params.data(), n);
        mm = 0.9f * mm + 0.1f * g;
        vv = 0.999f * vv + 0.001f * g.square();
        p -= 1e-9f * mm / (vv.sqrt() / 0.5f + 1e-8f);
      }
      const auto t4 = Clock::now();
      // training.ema_decay > 0: the parameter average (the trainer fuses it into Adam's pass).
      emaUpdate(avg.data(), params.data(), params.size(), 0.999, rep + 2);
      const auto t5 = Clock::now();
      if (rep >= 20) {
        tf.push_back(seconds(t0, t1));
        tl.push_back(seconds(t1, t2));
        tb.push_back(seconds(t2, t3));
        ta.push_back(seconds(t3, t4));
        te.push_back(seconds(t4, t5));
      }
    }
    const double total = median(tf) + median(tl) + median(tb) + median(ta);
    out["step_breakdown_1thread_batch256_us"] = {
        {"forward", 1e6 * median(tf)},
        {"loss", 1e6 * median(tl)},
        {"backward_incl_zeroing", 1e6 * median(tb)},
        {"adam", 1e6 * median(ta)},
        {"ema_update_not_in_total", 1e6 * median(te)},
        {"total", 1e6 * total},
        {"samples_per_s", B / total},
        {"gflop_per_s", flop_per_sample * B / total / 1e9}};
  }

  // --- Training throughput: one epoch of the real trainer ------------------------------------
  {
    const auto data = synthetic(n_train, 2);
    nlohmann::json runs = nlohmann::json::array();
    for (int threads : {1, 2}) {
      NemoConfig c = base;
      c.training.epochs = 1;
      c.training.threads = threads;
      c.training.validation_fraction = 0.1;
      const TrainResult r = train(c, data);
      const auto& e = r.history.back();
      runs.push_back({{"threads", threads},
                      {"train_samples", r.train_samples},
                      {"epoch_s", e.seconds},
                      {"samples_per_s", e.samples_per_s},
                      {"gflop_per_s", e.samples_per_s * flop_per_sample / 1e9},
                      {"atc_epoch_s_estimate", 499472.0 / e.samples_per_s}});
    }
    out["training_epoch"] = runs;
    // Parameter averaging (training.ema_decay) against none, 2 threads, one epoch each,
    // alternated after a warm-up epoch; medians of 5.
    std::vector<double> plain_s, ema_s;
    for (int rep = 0; rep < 6; ++rep)
      for (double d : {0.0, 0.999}) {
        NemoConfig c = base;
        c.training.epochs = 1;
        c.training.threads = 2;
        c.training.ema_decay = d;
        const double s = train(c, data).history.back().seconds;
        if (rep > 0) (d > 0 ? ema_s : plain_s).push_back(s);
      }
    out["training_epoch_ema"] = {{"threads", 2},
                                 {"ema_decay", 0.999},
                                 {"epoch_s_without", median(plain_s)},
                                 {"epoch_s_with", median(ema_s)},
                                 {"ratio", median(ema_s) / median(plain_s)}};
  }

  // --- Queries ----------------------------------------------------------------------------------
  {
    NemoModel model;
    model.network = base.network;
    model.normalization = base.normalization;
    model.params.resize(net.numParams());
    std::mt19937_64 rng(3);
    net.initialise(model.params.data(), rng);
    const NemoMap map(model, 0);
    std::uniform_real_distribution<double> ux(-60, 80), uy(-40, 20), ut(0, 86400);
    std::vector<QueryPoint> distinct(n_query), shared(n_query);
    for (std::size_t i = 0; i < n_query; ++i) {
      distinct[i] = {ux(rng), uy(rng), 1351036800.0 + ut(rng)};
      shared[i] = {distinct[i].x_m, distinct[i].y_m, 1351036800.0 + 43200.0};
    }
    auto rate = [&](const std::vector<QueryPoint>& pts, auto&& f) {
      f(pts);  // warm-up
      std::vector<double> ts;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = Clock::now();
        f(pts);
        ts.push_back(seconds(t0, Clock::now()));
      }
      return pts.size() / median(ts);
    };
    auto head = [&](const std::vector<QueryPoint>& p) {
      volatile float s = map.headOutputs(p)[0];
      (void)s;
    };
    auto mix = [&](const std::vector<QueryPoint>& p) {
      volatile auto s = map.queryBatch(p).size();
      (void)s;
    };
    std::vector<QueryPoint> small(distinct.begin(),
                                  distinct.begin() + std::min<std::size_t>(n_query, 200000));
    std::vector<QueryPoint> small_shared(shared.begin(), shared.begin() + small.size());
    std::vector<Velocity> vel(n_query, Velocity{1.0, 1.0});
    auto ll = [&](const std::vector<QueryPoint>& p) {
      volatile double s = map.logLikelihoodBatch(p, vel)[0];
      (void)s;
    };
    out["queries_per_s_both_cores"] = {
        {"logLikelihoodBatch_distinct_times", rate(distinct, ll)},
        {"logLikelihoodBatch_one_shared_time", rate(shared, ll)},
        {"head_outputs_distinct_times", rate(distinct, head)},
        {"head_outputs_one_shared_time", rate(shared, head)},
        {"mixtures_queryBatch_distinct_times", rate(small, mix)},
        {"mixtures_queryBatch_one_shared_time", rate(small_shared, mix)}};
    // Median single-query latency [µs] over 19 000 queries after 1 000 of warm-up.
    auto latency_us = [&](const NemoMap& m) {
      std::vector<double> lat;
      for (std::size_t i = 0; i < 20000; ++i) {
        const auto& q = distinct[i % distinct.size()];
        const auto t0 = Clock::now();
        volatile auto k = m.query(q.x_m, q.y_m, q.t_s)->size();
        (void)k;
        lat.push_back(seconds(t0, Clock::now()));
      }
      lat.erase(lat.begin(), lat.begin() + 1000);
      return 1e6 * median(lat);
    };
    out["single_query_latency_us"] = {{"median", latency_us(map)}};

    // A seed ensemble of 5 members (training.ensemble_members) against the one network above,
    // side by side: every query runs each member.
    NemoModel ens_model = model;
    for (int k = 1; k < 5; ++k) {
      ens_model.ensemble_params.emplace_back(net.numParams());
      net.initialise(ens_model.ensemble_params.back().data(), rng);
    }
    const NemoMap ens(ens_model, 0);
    const std::vector<Velocity> small_vel(small.size(), Velocity{1.0, 1.0});
    auto one_ll = [&](const std::vector<QueryPoint>& p) {
      volatile double s = map.logLikelihoodBatch(p, small_vel)[0];
      (void)s;
    };
    auto ens_ll = [&](const std::vector<QueryPoint>& p) {
      volatile double s = ens.logLikelihoodBatch(p, small_vel)[0];
      (void)s;
    };
    const double one_rate = rate(small, one_ll), ens_rate = rate(small, ens_ll);
    out["ensemble_of_5"] = {{"logLikelihoodBatch_distinct_times_per_s", ens_rate},
                            {"one_network_same_run_per_s", one_rate},
                            {"slowdown", one_rate / ens_rate},
                            {"single_query_latency_us_median", latency_us(ens)}};
  }
  std::cout << out.dump(2) << std::endl;
  return 0;
}
