// Training of the learned forecasters (Forecaster.hpp; docs/forecaster.md): Adam on shuffled
// mini-batches of the masked L1 loss (mlp) or the mixture's NLL (mixture; Gaussian, Laplace or
// correlated modes; plus the point head's L1 where it has one), data-parallel over a persistent
// worker pool (the batch in one contiguous chunk per thread, each chunk's gradient in its own
// buffer, the buffers summed in chunk order: deterministic for a seed and thread count), a
// checkpoint after the last epoch and at most every ForecasterCheckpoint::every_s before it, the
// learning rate of ForecasterTraining::lr_schedule. Per batch: one hand-over to the workers
// (forward, loss, backward), then the gradient sum and Adam on the calling thread.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include "ForecasterFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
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

struct ThreadState {  // one per chunk of the batch
  AlignedFloats grad;
  nn::Mlp<float>::Workspace ws;
  Matrix x, d_out;
  Eigen::ArrayXf diff;  // one window's y − target (the L1 loss)
  double loss_sum = 0.0;
};

// The mixture's mode anchors (the symmetry breaking of its initialisation): K centres of the
// windows' full-horizon targets (offsets [m], 2H values each) by k-means, seeded by k-means++
// (D² sampling from a generator of the training seed) and 25 Lloyd iterations, on at most 20 000
// windows (every ⌈n / 20 000⌉-th). Empty when fewer than K windows reach the full horizon.
// Mode k's offsets start at anchor k (the output layer's bias), so each mode starts on its own
// route and the responsibilities separate the routes from the first step: started alike, every
// mode takes half of every route, the spreads grow to cover both, and the modes stay merged in
// the mean (the collapse that ForecasterMixture.TwoRoutesCollapseWithoutAnchors measures).
std::vector<std::vector<double>> modeAnchors(const ForecasterWindows& w,
                                             const std::vector<std::uint32_t>& reached, int K,
                                             int tw, std::uint64_t seed) {
  std::vector<std::size_t> full;
  for (std::size_t i = 0; i < w.n; ++i)
    if (reached[i] == static_cast<std::uint32_t>(tw)) full.push_back(i);
  if (static_cast<int>(full.size()) < K) return {};
  const std::size_t stride = (full.size() + 19999) / 20000;
  std::vector<const float*> pts;
  for (std::size_t j = 0; j < full.size(); j += stride)
    pts.push_back(w.targets.data() + full[j] * static_cast<std::size_t>(tw));
  if (static_cast<int>(pts.size()) < K) return {};
  const auto d2 = [tw](const float* a, const std::vector<double>& c) {
    double s = 0;
    for (int j = 0; j < tw; ++j) s += (a[j] - c[j]) * (a[j] - c[j]);
    return s;
  };
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ull + 0x2u);
  std::vector<std::vector<double>> c;
  {
    const float* first = pts[static_cast<std::size_t>(rng() % pts.size())];
    c.emplace_back(first, first + tw);
  }
  std::vector<double> dmin(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) dmin[i] = d2(pts[i], c[0]);
  while (static_cast<int>(c.size()) < K) {
    double total = 0;
    for (const double d : dmin) total += d;
    std::size_t pick = 0;
    if (total > 0) {
      double u = std::uniform_real_distribution<double>(0.0, total)(rng);
      while (pick + 1 < pts.size() && u >= dmin[pick]) u -= dmin[pick++];
    } else {
      pick = static_cast<std::size_t>(rng() % pts.size());
    }
    c.emplace_back(pts[pick], pts[pick] + tw);
    for (std::size_t i = 0; i < pts.size(); ++i) dmin[i] = std::min(dmin[i], d2(pts[i], c.back()));
  }
  std::vector<int> label(pts.size(), 0);
  for (int it = 0; it < 25; ++it) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      double best = d2(pts[i], c[0]);
      label[i] = 0;
      for (int k = 1; k < K; ++k) {
        const double d = d2(pts[i], c[k]);
        if (d < best) best = d, label[i] = k;
      }
    }
    std::vector<std::vector<double>> sum(K, std::vector<double>(tw, 0.0));
    std::vector<std::size_t> count(K, 0);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      ++count[label[i]];
      for (int j = 0; j < tw; ++j) sum[label[i]][j] += pts[i][j];
    }
    for (int k = 0; k < K; ++k)  // an empty cluster keeps its centre
      if (count[k] > 0)
        for (int j = 0; j < tw; ++j) c[k][j] = sum[k][j] / static_cast<double>(count[k]);
  }
  return c;
}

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
  if (header.kind == "mlp" && header.point_head)
    throw InvalidArgument(
        "forecaster.point_head: the map-free MLP (kind mlp) is a point forecaster");
  if (header.kind == "mlp" && header.density != "gaussian")
    throw InvalidArgument("forecaster.density = '" + header.density +
                          "'; the map-free MLP (kind mlp) has no mode density");
  if (header.kind == "mlp" && header.map_path != "cv")
    throw InvalidArgument("forecaster.map_path = '" + header.map_path +
                          "'; the map-free MLP (kind mlp) reads no map");
  if (mixture) checkMapPath(header.map_path, "forecaster.map_path");
  checkForecasterFrame(header.frame, "forecaster.frame");
  checkForecasterTarget(header.target, "forecaster.target");
  checkForecasterPosition(header.position, "forecaster.position");
  const ForecasterDensity density =
      mixture ? parseForecasterDensity(header.density, "forecaster.density")
              : ForecasterDensity::kGaussian;
  if (mixture && !header.map_zero && (!maps || !maps->map))
    throw InvalidArgument("the mixture forecaster needs a map (or map inputs set to zero)");
  const int K = header.modes, H = header.horizon_steps;
  const int loadings_at = header.loadings_offset();  // the correlated density's loadings
  header.widths = {header.input_dim()};
  for (int l = 0; l < opt.hidden_layers; ++l) header.widths.push_back(opt.hidden_width);
  header.widths.push_back(header.output_dim());
  checkForecasterHeader(header);  // before any window is cut: the model must load again
  const nn::Mlp<float> net(header.widths);
  const std::size_t P = net.numParams();
  const int in = header.input_dim(), out = header.output_dim();

  const ForecasterWindows w =
      forecasterWindows(header, trajectories, opt.window_stride_steps, mixture ? maps : nullptr);
  if (w.n == 0)
    throw InvalidArgument("train-forecaster: no training window (a track needs " +
                          std::to_string(header.observe_points + 1) + " points on the " +
                          formatNumber(header.dt_s) + " s grid)");
  if (mixture && !header.map_zero) {
    // A map that answers no query along any window (a heading-only STeF-map, a map of another
    // place or time base) gives all-zero map inputs: a "map-conditioned" model that reads nothing.
    const int in_dim = header.input_dim(), base = 2 * header.observe_points + 2;
    const int F = header.map_features_per_point(),
              points = static_cast<int>(header.map_times_s.size());
    std::size_t answered = 0;
    for (std::size_t i = 0; i < w.n; ++i) {
      const float* x = w.inputs.data() + i * static_cast<std::size_t>(in_dim) + base;
      for (int q = 0; q < points; ++q)
        if (x[q * F] != 0.f) {
          ++answered;
          break;
        }
    }
    if (answered == 0)
      throw MapAnswersNothing(
          "the map (" + header.map_type + ") answers no query along any of the " +
          std::to_string(w.n) +
          " training windows: the forecaster would read nothing from it (a heading-only map, "
          "or a map of another place or time base); give a map with velocity mixtures there, "
          "or --zero-map-inputs for the ablation");
  }

  ForecasterModel model;
  model.header = header;
  AlignedFloats params(P, 0.f), adam_m(P, 0.f), adam_v(P, 0.f);
  std::int64_t step = 0;
  int epoch_done = 0;
  {
    std::mt19937_64 rng(opt.seed * 0x9e3779b97f4a7c15ull + 0x1u);
    net.initialise(params.data(), rng);
  }
  // The windows' bytes (inputs with the map's answers, targets, masks) are part of the
  // fingerprint: a recording shifted by half a metre has the window count and bounds of the
  // original, and resumed onto it before they were.
  const std::string fingerprint =
      trainingFingerprint(header, opt, w.n, windowsHash(w.inputs, w.targets, w.mask));
  if (checkpoint.resume && !checkpoint.path.empty() && std::filesystem::exists(checkpoint.path)) {
    ForecasterCheckpointState st = loadForecasterCheckpoint(checkpoint.path);
    if (st.fingerprint != fingerprint)
      throw InvalidArgument(checkpoint.path +
                            ": cannot resume: the checkpoint's settings or data differ from this "
                            "run's (" +
                            st.fingerprint + " vs " + fingerprint + ")");
    // The epoch and step are outside the checksum's reach (the header): a checkpoint past this
    // run's end would be returned as a model of fewer epochs than it was trained, and an epoch of
    // 10^12 ran as a negative one for ever.
    const int run_epochs = trainingEpochs(opt, w.n);
    const std::int64_t batches =
        static_cast<std::int64_t>((w.n + static_cast<std::size_t>(opt.batch_size) - 1) /
                                  static_cast<std::size_t>(opt.batch_size));
    if (st.epoch < 0 || st.epoch > run_epochs)
      throw InvalidArgument(checkpoint.path + ": cannot resume: the checkpoint holds " +
                            std::to_string(st.epoch) + " epochs, this run trains " +
                            std::to_string(run_epochs) +
                            " (forecaster.epochs); give at least as many, or train from the "
                            "first epoch without --resume");
    if (st.step != static_cast<std::int64_t>(st.epoch) * batches)
      throw InvalidArgument(checkpoint.path + ": cannot resume: the checkpoint's step " +
                            std::to_string(st.step) + " is not its " + std::to_string(st.epoch) +
                            " epochs of " + std::to_string(batches) +
                            " batches (an edited or corrupted checkpoint)");
    params.assign(st.params.begin(), st.params.end());
    adam_m.assign(st.adam_m.begin(), st.adam_m.end());
    adam_v.assign(st.adam_v.begin(), st.adam_v.end());
    step = st.step;
    epoch_done = st.epoch;
  }

  const int threads = resolveThreads(opt.threads);
  nn::WorkerPool pool(threads);
  // The buffers of each chunk of the batch. Full batches and the last, shorter one keep apart
  // sets, so that no buffer is ever resized: a chunk may run on another thread than the last time,
  // and a buffer reallocated by another thread than the one that allocated it made glibc hand its
  // pages back and fault them in again on every batch.
  std::vector<ThreadState> full_states(threads), last_states(threads);
  for (auto* set : {&full_states, &last_states})
    for (auto& t : *set) t.grad.assign(P, 0.f);
  const int tw = header.output_dim_targets();
  // The reached coordinates of every window, counted once. forecasterWindows' masks are a prefix
  // of ones (the steps the truth reaches) and zeros after it, so the loss reads every window's
  // mask from one shared row, ones then zeros (mask_rows + tw − reached: the same values at a
  // cache-resident address instead of a random row of w.mask), and the batch's count is the exact
  // integer the per-batch sum of the mask gave. A mask of another shape is read as it is.
  std::vector<std::uint32_t> reached(w.n, 0);
  bool prefix_masks = true;
  for (std::size_t i = 0; i < w.n; ++i) {
    const float* mk = w.mask.data() + i * static_cast<std::size_t>(tw);
    int c = 0;
    while (c < tw && mk[c] == 1.f) ++c;
    for (int k = c; k < tw; ++k) prefix_masks = prefix_masks && mk[k] == 0.f;
    reached[i] = static_cast<std::uint32_t>(c);
  }
  std::vector<double> mask_sums;  // only for masks that are not 0/1 prefixes
  if (!prefix_masks) {
    mask_sums.assign(w.n, 0.0);
    for (std::size_t i = 0; i < w.n; ++i)
      for (int k = 0; k < tw; ++k) mask_sums[i] += w.mask[i * static_cast<std::size_t>(tw) + k];
  }
  AlignedFloats mask_rows(2 * static_cast<std::size_t>(tw), 0.f);
  std::fill_n(mask_rows.begin(), tw, 1.f);
  const auto maskOf = [&](std::size_t idx) {
    return prefix_masks ? mask_rows.data() + (tw - reached[idx])
                        : w.mask.data() + idx * static_cast<std::size_t>(tw);
  };
  // A fresh mixture's modes start on the anchors (modeAnchors); a resumed run has its parameters.
  if (mixture && opt.mode_anchors && epoch_done == 0 && step == 0) {
    const auto anchors = modeAnchors(w, reached, K, tw, opt.seed);
    const nn::LinearSlot& last = net.layers().back();
    for (std::size_t k = 0; k < anchors.size(); ++k)
      for (int j = 0; j < tw; ++j)
        params[last.b + 3 * static_cast<std::size_t>(H) * k + j] =
            static_cast<float>(anchors[k][j]);
  }
  // Adam's chunks: the ones a pool.run over the P parameters would give each thread, run here on
  // the calling thread in thread order (the same arithmetic on the same slices, so bitwise the
  // result of running them in parallel; the update is too small to pay for a second hand-over to
  // the workers per batch).
  const std::size_t adam_chunk = (P + threads - 1) / static_cast<std::size_t>(threads);
  const auto t_begin = std::chrono::steady_clock::now();
  const std::size_t B = static_cast<std::size_t>(opt.batch_size);
  const int epochs = trainingEpochs(opt, w.n);
  const std::int64_t total_steps =
      static_cast<std::int64_t>(epochs) * static_cast<std::int64_t>((w.n + B - 1) / B);
  double checkpoint_s = 0.0;  // training seconds at the last checkpoint
  for (int epoch = epoch_done; epoch < epochs; ++epoch) {
    const std::vector<std::uint32_t> order = epochOrder(w.n, opt.seed, epoch);
    double epoch_loss = 0.0, epoch_count = 0.0;
    for (std::size_t b0 = 0; b0 < w.n; b0 += B) {
      const std::size_t nb = std::min(B, w.n - b0);
      double count = 0.0;  // reached coordinates in the batch (mixture: reached steps)
      if (prefix_masks) {
        std::uint64_t coords = 0;
        for (std::size_t i = 0; i < nb; ++i) coords += reached[order[b0 + i]];
        count = static_cast<double>(coords);
      } else {
        for (std::size_t i = 0; i < nb; ++i) count += mask_sums[order[b0 + i]];
      }
      if (mixture) count *= 0.5;
      if (count <= 0) continue;
      const float inv = static_cast<float>(1.0 / count);
      const int used = static_cast<int>(std::min<std::size_t>(threads, nb));
      std::vector<ThreadState>& ts = nb == B ? full_states : last_states;
      for (auto& t : ts) t.loss_sum = 0.0;  // a chunk left empty adds nothing
      // One hand-over per batch: chunk `part` of the batch (one per thread, contiguous) is run by
      // whichever thread is free and keeps its own buffers, so the sum below is the same whatever
      // thread ran it.
      pool.runBalanced(nb, [&](std::size_t b, std::size_t e, int part) {
        ThreadState& t = ts[part];
        const int m = static_cast<int>(e - b);
        t.x.resize(in, m);
        for (int c = 0; c < m; ++c) {
          const std::size_t idx = order[b0 + b + c];
          std::copy_n(w.inputs.data() + idx * in, in, t.x.col(c).data());
          // The window's target row is read after the forward pass: fetch it now (a random row
          // of a large buffer, which would otherwise stall the loss on memory).
          const float* tg = w.targets.data() + idx * tw;
          for (int k = 0; k < tw; k += 16) __builtin_prefetch(tg + k, 0, 2);
          __builtin_prefetch(tg + tw - 1, 0, 2);
        }
        const Matrix& y = net.forward(params.data(), t.x, t.ws);
        t.d_out.resize(out, m);
        double loss = 0.0;
        for (int c = 0; c < m; ++c) {
          const std::size_t idx = order[b0 + b + c];
          const float* tg = w.targets.data() + idx * tw;
          const float* mk = maskOf(idx);
          if (mixture) {
            t.d_out.col(c).setZero();
            loss += mixtureNll<float>(y.col(c).data(), tg, mk, K, H, t.d_out.col(c).data(), density,
                                      loadings_at);
            if (header.point_head)
              loss += pointHeadL1<float>(y.col(c).data() + 3 * H * K + K, tg, mk, H,
                                         static_cast<float>(opt.point_head_weight),
                                         t.d_out.col(c).data() + 3 * H * K + K);
            t.d_out.col(c) *= inv;
            continue;
          }
          // The masked L1: |y − target| where reached, its gradient mask · inv · sign(y − target)
          // (sign as two comparisons: exactly ±1 or 0, vectorised). The loss is summed per window
          // in float (it is only reported).
          using ConstArr = Eigen::Map<const Eigen::ArrayXf>;
          const ConstArr target(tg, out), reach(mk, out);
          t.diff = y.col(c).array() - target;
          loss += static_cast<double>((reach * t.diff.abs()).sum());
          t.d_out.col(c).array() = (reach * inv) * ((t.diff > 0.f).template cast<float>() -
                                                    (t.diff < 0.f).template cast<float>());
        }
        t.loss_sum = loss;
        net.backward(params.data(), t.x, t.ws, t.d_out, t.grad.data());
      });
      for (int tid = 0; tid < used; ++tid) epoch_loss += ts[tid].loss_sum;
      epoch_count += count;
      ++step;
      const nn::AdamStep adam =
          nn::AdamStep::at(step, learningRateAt(opt, step, total_steps), opt.beta1, opt.beta2,
                           opt.epsilon, opt.weight_decay);
      for (int chunk = 0; chunk < threads; ++chunk) {
        using Arr = Eigen::Map<Eigen::ArrayXf>;
        const std::size_t b = std::min(P, chunk * adam_chunk), e = std::min(P, b + adam_chunk);
        if (b >= e) continue;
        const Eigen::Index len = static_cast<Eigen::Index>(e - b);
        Arr g(ts[0].grad.data() + b, len);
        for (int tid = 1; tid < used; ++tid) g += Arr(ts[tid].grad.data() + b, len);
        Arr p(params.data() + b, len), mm(adam_m.data() + b, len), vv(adam_v.data() + b, len);
        nn::adamUpdate(p, mm, vv, g, adam);
        for (int tid = 0; tid < used; ++tid) Arr(ts[tid].grad.data() + b, len).setZero();
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    // A checkpoint after the last epoch and at most every checkpoint.every_s before it (small
    // recordings run thousands of short epochs under --min-steps).
    if (!checkpoint.path.empty() &&
        (epoch + 1 == epochs || seconds - checkpoint_s >= checkpoint.every_s)) {
      checkpoint_s = seconds;
      ForecasterCheckpointState st;
      st.fingerprint = fingerprint;
      st.epoch = epoch + 1;
      st.step = step;
      st.params.assign(params.begin(), params.end());
      st.adam_m.assign(adam_m.begin(), adam_m.end());
      st.adam_v.assign(adam_v.begin(), adam_v.end());
      saveForecasterCheckpoint(header, st, checkpoint.path);
    }
    if (progress) progress(epoch + 1, epochs, epoch_loss / std::max(1.0, epoch_count), seconds);
  }
  model.params.assign(params.begin(), params.end());
  return model;
}

}  // namespace lhmp::predictor
