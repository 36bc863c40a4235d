// Training of the learned MLP forecaster (Forecaster.hpp; docs/forecaster.md): Adam on shuffled
// mini-batches of the masked L1 loss, data-parallel over a persistent worker pool (each thread a
// contiguous chunk of the batch, gradients summed in thread order: deterministic for a seed and
// thread count), a checkpoint after every epoch.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

#include "ForecasterFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nn/Adam.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/nn/WorkerPool.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

using Matrix = Eigen::MatrixXf;
// Buffers aligned as Eigen's own allocations: Eigen's vectorised kernels peel a different number
// of scalar iterations depending on a pointer's alignment, so bitwise reproducible training needs
// every buffer the network reads or writes aligned alike.
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

// SplitMix64: the per-epoch shuffle's generator (a hand-rolled draw, the same everywhere).
std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// The order of epoch e: Fisher–Yates from a generator seeded by (seed, e).
std::vector<std::uint32_t> epochOrder(std::size_t n, std::uint64_t seed, int epoch) {
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::uint64_t s = seed * 0x100000001b3ull + static_cast<std::uint64_t>(epoch) + 0x51u;
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(splitmix(s) % i);
    std::swap(order[i - 1], order[j]);
  }
  return order;
}

struct ThreadState {
  AlignedFloats grad;
  nn::Mlp<float>::Workspace ws;
  Matrix x, d_out;
  double loss_sum = 0.0;
};

}  // namespace

ForecasterModel trainForecaster(ForecasterHeader header,
                                const std::vector<Trajectory>& trajectories,
                                const ForecasterTraining& opt,
                                const ForecasterCheckpoint& checkpoint,
                                const ForecasterProgressFn& progress, const ForecasterMaps* maps) {
  opt.validate();
  if (header.kind != "mlp" && header.kind != "mixture")
    throw InvalidArgument("forecaster kind = '" + header.kind + "'; must be one of: mlp, mixture");
  const bool mixture = header.mixture();
  if (mixture && (header.modes < 1 || header.modes > 64))
    throw InvalidArgument("forecaster.modes = " + std::to_string(header.modes) +
                          "; must be in [1, 64]");
  if (mixture && !header.map_zero && (!maps || !maps->map))
    throw InvalidArgument("the mixture forecaster needs a map (or map inputs set to zero)");
  const int K = header.modes, H = header.horizon_steps;
  header.widths = {header.input_dim()};
  for (int l = 0; l < opt.hidden_layers; ++l) header.widths.push_back(opt.hidden_width);
  header.widths.push_back(header.output_dim());
  const nn::Mlp<float> net(header.widths);
  const std::size_t P = net.numParams();
  const int in = header.input_dim(), out = header.output_dim();

  const ForecasterWindows w =
      forecasterWindows(header, trajectories, opt.window_stride_steps, mixture ? maps : nullptr);
  if (w.n == 0)
    throw InvalidArgument("train-forecaster: no training window (a track needs " +
                          std::to_string(header.observe_points + 1) + " points on the " +
                          std::to_string(header.dt_s) + " s grid)");

  ForecasterModel model;
  model.header = header;
  AlignedFloats params(P, 0.f), adam_m(P, 0.f), adam_v(P, 0.f);
  std::int64_t step = 0;
  int epoch_done = 0;
  {
    std::mt19937_64 rng(opt.seed * 0x9e3779b97f4a7c15ull + 0x1u);
    net.initialise(params.data(), rng);
  }
  const std::string fingerprint = trainingFingerprint(header, opt, w.n);
  if (checkpoint.resume && !checkpoint.path.empty() && std::filesystem::exists(checkpoint.path)) {
    ForecasterCheckpointState st = loadForecasterCheckpoint(checkpoint.path);
    if (st.fingerprint != fingerprint)
      throw InvalidArgument(checkpoint.path +
                            ": cannot resume: the checkpoint's settings or data differ from this "
                            "run's (" +
                            st.fingerprint + " vs " + fingerprint + ")");
    params.assign(st.params.begin(), st.params.end());
    adam_m.assign(st.adam_m.begin(), st.adam_m.end());
    adam_v.assign(st.adam_v.begin(), st.adam_v.end());
    step = st.step;
    epoch_done = st.epoch;
  }

  const int threads = resolveThreads(opt.threads);
  nn::WorkerPool pool(threads);
  std::vector<ThreadState> ts(threads);
  for (auto& t : ts) t.grad.assign(P, 0.f);
  const auto t_begin = std::chrono::steady_clock::now();
  const std::size_t B = static_cast<std::size_t>(opt.batch_size);
  for (int epoch = epoch_done; epoch < opt.epochs; ++epoch) {
    const std::vector<std::uint32_t> order = epochOrder(w.n, opt.seed, epoch);
    double epoch_loss = 0.0, epoch_count = 0.0;
    for (std::size_t b0 = 0; b0 < w.n; b0 += B) {
      const std::size_t nb = std::min(B, w.n - b0);
      double count = 0.0;  // reached coordinates in the batch (mixture: reached steps)
      const int tw = header.output_dim_targets();
      for (std::size_t i = 0; i < nb; ++i) {
        const float* mk = w.mask.data() + static_cast<std::size_t>(order[b0 + i]) * tw;
        for (int k = 0; k < tw; ++k) count += mk[k];
      }
      if (mixture) count *= 0.5;
      if (count <= 0) continue;
      const float inv = static_cast<float>(1.0 / count);
      const int used = static_cast<int>(std::min<std::size_t>(threads, nb));
      pool.run(nb, [&](std::size_t b, std::size_t e, int tid) {
        ThreadState& t = ts[tid];
        const int m = static_cast<int>(e - b);
        t.x.resize(in, m);
        for (int c = 0; c < m; ++c) {
          const std::size_t idx = order[b0 + b + c];
          std::copy_n(w.inputs.data() + idx * in, in, t.x.col(c).data());
        }
        const Matrix& y = net.forward(params.data(), t.x, t.ws);
        t.d_out.resize(out, m);
        double loss = 0.0;
        const int tw = header.output_dim_targets();
        for (int c = 0; c < m; ++c) {
          const std::size_t idx = order[b0 + b + c];
          const float* tg = w.targets.data() + idx * tw;
          const float* mk = w.mask.data() + idx * tw;
          if (mixture) {
            t.d_out.col(c).setZero();
            loss += mixtureNll<float>(y.col(c).data(), tg, mk, K, H, t.d_out.col(c).data());
            t.d_out.col(c) *= inv;
            continue;
          }
          for (int k = 0; k < out; ++k) {
            const float d = y(k, c) - tg[k];
            loss += mk[k] * std::abs(d);
            t.d_out(k, c) = mk[k] * inv * (d > 0.f ? 1.f : (d < 0.f ? -1.f : 0.f));
          }
        }
        t.loss_sum = loss;
        net.backward(params.data(), t.x, t.ws, t.d_out, t.grad.data());
      });
      for (int tid = 0; tid < used; ++tid) epoch_loss += ts[tid].loss_sum;
      epoch_count += count;
      ++step;
      const nn::AdamStep adam =
          nn::AdamStep::at(step, opt.learning_rate, opt.beta1, opt.beta2, opt.epsilon);
      pool.run(P, [&](std::size_t b, std::size_t e, int) {
        using Arr = Eigen::Map<Eigen::ArrayXf>;
        const Eigen::Index len = static_cast<Eigen::Index>(e - b);
        Arr g(ts[0].grad.data() + b, len);
        for (int tid = 1; tid < used; ++tid) g += Arr(ts[tid].grad.data() + b, len);
        Arr p(params.data() + b, len), mm(adam_m.data() + b, len), vv(adam_v.data() + b, len);
        nn::adamUpdate(p, mm, vv, g, adam);
        for (int tid = 0; tid < used; ++tid) Arr(ts[tid].grad.data() + b, len).setZero();
      });
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    if (!checkpoint.path.empty()) {
      ForecasterCheckpointState st;
      st.fingerprint = fingerprint;
      st.epoch = epoch + 1;
      st.step = step;
      st.params.assign(params.begin(), params.end());
      st.adam_m.assign(adam_m.begin(), adam_m.end());
      st.adam_v.assign(adam_v.begin(), adam_v.end());
      saveForecasterCheckpoint(header, st, checkpoint.path);
    }
    if (progress) progress(epoch + 1, opt.epochs, epoch_loss / std::max(1.0, epoch_count), seconds);
  }
  model.params.assign(params.begin(), params.end());
  return model;
}

}  // namespace lhmp::predictor
