// The trainer's passes of the network over its rows (Trainer.hpp): one step's gradient on the
// threads (one chunk per thread, or data-parallel micro-batches), its sum over the ranks of a
// distributed run, the learning-rate schedule and the validation NLL.

#include <algorithm>
#include <cmath>
#include <limits>

#include "TrainDetail.hpp"
#include "lhmp/nemo/Loss.hpp"

namespace lhmp::nemo::detail {
namespace {
constexpr int kEvalSubBatch = 1024;
}  // namespace

int stepGradients(const Network<float>& net, const float* params, const CompactRows& train_rows,
                  const StepRows& step, int m, const float* batch_masks, int W, int threads,
                  nn::WorkerPool& pool, std::vector<ThreadState>& ts) {
  const int D = net.outputDim();
  const int J = net.config().components;
  const std::vector<std::uint32_t>& step_rows = step.rows;
  const std::vector<std::uint32_t>& step_cols = step.cols;
  const int m_local = static_cast<int>(step_rows.size());
  const float scale = 1.0f / static_cast<float>(m);
  // Forward and backward of the step's local samples [b, e) on one thread; adds to its
  // gradient and loss.
  auto chunk = [&](ThreadState& t, std::size_t b, std::size_t e) {
    const int k = static_cast<int>(e - b);
    if (k <= 0) return;
    t.x.resize(k), t.y.resize(k), t.tau.resize(k), t.speed.resize(k), t.heading.resize(k);
    for (int i = 0; i < k; ++i) {
      const std::size_t r = step_rows[b + i];
      t.x[i] = train_rows.x[r], t.y[i] = train_rows.y[r], t.tau[i] = train_rows.tau[r];
      t.speed[i] = train_rows.speed[r], t.heading[i] = train_rows.heading[r];
    }
    const float* masks = nullptr;
    if (batch_masks) {
      t.masks.resize(static_cast<std::size_t>(kDropoutSites) * k);
      for (int s = 0; s < kDropoutSites; ++s)
        for (int i = 0; i < k; ++i) t.masks[s * k + i] = batch_masks[s * m + step_cols[b + i]];
      masks = t.masks.data();
    }
    Network<float>::Batch bt{t.x.data(), t.y.data(), k, t.tau.data(), k, nullptr, masks};
    net.forward(params, bt, t.ws);
    t.d_out.resize(static_cast<std::size_t>(D) * k);
    double acc = 0.0;
    for (int i = 0; i < k; ++i)
      acc += mixtureNll<float>(t.ws.out.col(i).data(), J, t.speed[i], t.heading[i],
                               t.d_out.data() + static_cast<std::size_t>(i) * D, scale);
    t.loss_sum += acc;
    net.backward(params, bt, t.ws, t.d_out.data(), t.grad.data());
  };
  for (auto& t : ts) t.loss_sum = 0.0;
  if (W == 1) {
    // The published step: the batch split into one contiguous chunk per thread.
    pool.run(static_cast<std::size_t>(m_local),
             [&](std::size_t b, std::size_t e, int tid) { chunk(ts[tid], b, e); });
  } else {
    // Data-parallel workers: micro-batch w is the step's samples [w·mb, (w+1)·mb), one
    // forward/backward each; a thread runs its workers one after the other.
    const std::size_t mb = (static_cast<std::size_t>(m_local) + W - 1) / W;
    pool.run(static_cast<std::size_t>(W), [&](std::size_t b, std::size_t e, int tid) {
      for (std::size_t w = b; w < e; ++w)
        chunk(ts[tid], std::min<std::size_t>(w * mb, m_local),
              std::min<std::size_t>((w + 1) * mb, m_local));
    });
  }
  return std::min<int>(threads, std::max(1, W == 1 ? m_local : W));
}

int sumOverRanks(const Communicator& comm, std::size_t P, int used, nn::WorkerPool& pool,
                 std::vector<ThreadState>& ts) {
  pool.run(P, [&](std::size_t b, std::size_t e, int) {
    using Arr = Eigen::Map<Eigen::ArrayXf>;
    const Eigen::Index len = static_cast<Eigen::Index>(e - b);
    Arr g(ts[0].grad.data() + b, len);
    for (int tid = 1; tid < used; ++tid) {
      Arr o(ts[tid].grad.data() + b, len);
      g += o;
      o.setZero();
    }
  });
  comm.sum_floats(ts[0].grad.data(), P);
  return 1;
}

double stepLearningRate(const TrainOptions& opt, std::int64_t step, std::size_t n_train,
                        std::size_t step_samples) {
  double lr = opt.learning_rate;
  if (opt.lr_schedule == LrSchedule::kCosine) {
    // Half a cosine over the planned steps: step 1 at learning_rate, the last planned step at
    // lr_min_fraction × learning_rate; the step counter survives a resume.
    const double planned = static_cast<double>(opt.epochs) *
                           static_cast<double>((n_train + step_samples - 1) / step_samples);
    const double progress = planned > 1 ? std::min(1.0, (step - 1) / (planned - 1)) : 1.0;
    const double floor = opt.lr_min_fraction;
    lr *= floor + (1.0 - floor) * 0.5 * (1.0 + std::cos(3.14159265358979323846 * progress));
  }
  return lr;
}

double validationNll(const Network<float>& net, const float* p, const CompactRows& rows,
                     std::size_t n_total, int threads, nn::WorkerPool& pool,
                     std::vector<ThreadState>& ts, const Communicator* comm) {
  if (n_total == 0) return std::numeric_limits<double>::quiet_NaN();
  const int J = net.config().components;
  const std::size_t n_local = rows.size();
  const std::size_t n_sub = (n_local + kEvalSubBatch - 1) / kEvalSubBatch;
  std::vector<double> sums(threads, 0.0);
  pool.run(n_sub, [&](std::size_t b, std::size_t e, int tid) {
    ThreadState& t = ts[tid];
    double acc = 0.0;
    for (std::size_t s = b; s < e; ++s) {
      const std::size_t lo = s * kEvalSubBatch, hi = std::min(n_local, lo + kEvalSubBatch);
      const int m = static_cast<int>(hi - lo);
      Network<float>::Batch bt{
          rows.x.data() + lo, rows.y.data() + lo, m, rows.tau.data() + lo, m, nullptr, nullptr};
      net.forward(p, bt, t.ws);
      for (int i = 0; i < m; ++i)
        acc += mixtureNll<float>(t.ws.out.col(i).data(), J, rows.speed[lo + i],
                                 rows.heading[lo + i], nullptr);
    }
    sums[tid] = acc;
  });
  double total = 0.0;
  for (double s : sums) total += s;
  if (comm) comm->sum_doubles(&total, 1);
  return total / static_cast<double>(n_total);
}

}  // namespace lhmp::nemo::detail
