// lhmp::nn (issue 40): the layers' gradients against central finite differences, the PyTorch
// default initialisation's bounds, Adam against hand-computed steps, and the worker pool's chunks.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lhmp/nn/Adam.hpp"
#include "lhmp/nn/Linear.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/nn/WorkerPool.hpp"

namespace lhmp::nn {
namespace {

using MatrixD = Eigen::MatrixXd;

// A scalar loss of the output with a non-trivial gradient: Σ c_k y_k + 0.5 Σ y_k².
double lossOf(const MatrixD& y, const MatrixD& c) {
  return (c.array() * y.array()).sum() + 0.5 * y.squaredNorm();
}

TEST(Nn, MlpGradientsMatchFiniteDifferences) {
  const Mlp<double> net({3, 5, 4, 2});
  ASSERT_EQ(net.numParams(), static_cast<std::size_t>(5 * 3 + 5 + 4 * 5 + 4 + 2 * 4 + 2));
  std::vector<double> p(net.numParams());
  std::mt19937_64 rng(3);
  net.initialise(p.data(), rng);
  MatrixD x = MatrixD::Random(3, 6);
  MatrixD c = MatrixD::Random(2, 6);
  Mlp<double>::Workspace ws;
  const MatrixD y = net.forward(p.data(), x, ws);
  const MatrixD d_out = c + y;
  std::vector<double> grad(p.size(), 0.0);
  MatrixD d_x;
  net.backward(p.data(), x, ws, d_out, grad.data(), &d_x);
  const double h = 1e-6;
  int checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::vector<double> a = p, b = p;
    a[i] += h;
    b[i] -= h;
    Mlp<double>::Workspace wa, wb;
    const double fd =
        (lossOf(net.forward(a.data(), x, wa), c) - lossOf(net.forward(b.data(), x, wb), c)) /
        (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "parameter " << i;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(p.size()));
  for (int r = 0; r < x.rows(); ++r)
    for (int k = 0; k < x.cols(); ++k) {
      MatrixD a = x, b = x;
      a(r, k) += h;
      b(r, k) -= h;
      Mlp<double>::Workspace wa, wb;
      const double fd =
          (lossOf(net.forward(p.data(), a, wa), c) - lossOf(net.forward(p.data(), b, wb), c)) /
          (2 * h);
      EXPECT_NEAR(d_x(r, k), fd, 1e-6 * std::max(1.0, std::abs(fd)));
    }
}

TEST(Nn, PytorchDefaultInitStaysWithinOneOverSqrtIn) {
  std::size_t off = 0;
  const LinearSlot s = placeLinear(off, 256, 10);
  EXPECT_EQ(off, s.size());
  std::vector<float> p(off);
  std::mt19937_64 rng(0);
  pytorchDefaultInit(p.data(), s, rng);
  const double bound = 1.0 / std::sqrt(10.0);
  double mx = 0, sum2 = 0;
  for (const float v : p) {
    mx = std::max(mx, std::abs(static_cast<double>(v)));
    sum2 += v * v;
  }
  EXPECT_LE(mx, bound);
  EXPECT_GT(mx, 0.95 * bound);
  // U(±a) has variance a²/3.
  EXPECT_NEAR(sum2 / p.size(), bound * bound / 3, 0.1 * bound * bound / 3);
}

TEST(Nn, AdamStepsAreTorchs) {
  // torch.optim.Adam(lr = 0.1): p = 1, g = 0.5 then g = −0.25. Step 1: m̂ = 0.5, v̂ = 0.25, p = 1 −
  // 0.1 · 0.5 / (0.5 + 1e−8). Step 2 by hand from m = 0.9·0.05 − 0.025, v = 0.999·2.5e−4 +
  // 0.001·0.0625.
  std::vector<float> p{1.f}, m{0.f}, v{0.f}, g{0.5f};
  FloatSlice P(p.data(), 1), M(m.data(), 1), V(v.data(), 1), G(g.data(), 1);
  adamUpdate(P, M, V, G, AdamStep::at(1, 0.1, 0.9, 0.999, 1e-8));
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-8), 1e-6);
  g[0] = -0.25f;
  adamUpdate(P, M, V, G, AdamStep::at(2, 0.1, 0.9, 0.999, 1e-8));
  const double m2 = 0.9 * 0.05 + 0.1 * -0.25, v2 = 0.999 * 0.00025 + 0.001 * 0.0625;
  const double mh = m2 / (1 - 0.81), vh = v2 / (1 - 0.999 * 0.999);
  EXPECT_NEAR(p[0], 0.9 - 0.1 * mh / (std::sqrt(vh) + 1e-8), 1e-6);
}

TEST(Nn, WorkerPoolCoversEveryIndexOnceInContiguousChunks) {
  WorkerPool pool(3);
  std::vector<std::atomic<int>> hits(100);
  std::vector<int> owner(100, -1);
  pool.run(100, [&](std::size_t b, std::size_t e, int t) {
    for (std::size_t i = b; i < e; ++i) {
      ++hits[i];
      owner[i] = t;
    }
  });
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(hits[i], 1);
    if (i > 0) EXPECT_GE(owner[i], owner[i - 1]);
  }
  EXPECT_THROW(pool.run(10,
                        [](std::size_t, std::size_t, int t) {
                          if (t == 1) throw std::runtime_error("x");
                        }),
               std::runtime_error);
}

TEST(Nn, WorkerPoolBalancedRunsRunsTheSameChunksOnceEach) {
  WorkerPool pool(3);
  for (const std::size_t n : {1, 2, 5, 100}) {
    // run()'s chunks, recorded by thread index.
    std::vector<std::pair<std::size_t, std::size_t>> fixed(3, {0, 0}), balanced(3, {0, 0});
    pool.run(n, [&](std::size_t b, std::size_t e, int t) { fixed[t] = {b, e}; });
    std::vector<std::atomic<int>> hits(n);
    std::vector<std::atomic<int>> calls(3);
    for (int rep = 0; rep < 50; ++rep)  // many runs: late workers find nothing left to take
      pool.runBalanced(n, [&](std::size_t b, std::size_t e, int chunk) {
        ++calls[chunk];
        balanced[chunk] = {b, e};
        for (std::size_t i = b; i < e; ++i) ++hits[i];
      });
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i], 50) << "n " << n << " index " << i;
    EXPECT_EQ(balanced, fixed) << "n " << n;
    for (int c = 0; c < 3; ++c)
      if (fixed[c].second > fixed[c].first || (n == 1 && c == 0)) EXPECT_EQ(calls[c], 50);
  }
  EXPECT_THROW(pool.runBalanced(10,
                                [](std::size_t, std::size_t, int chunk) {
                                  if (chunk == 2) throw std::runtime_error("x");
                                }),
               std::runtime_error);
  // The pool still works after the exception, in both modes.
  std::atomic<int> after{0};
  pool.runBalanced(9, [&](std::size_t b, std::size_t e, int) { after += static_cast<int>(e - b); });
  pool.run(9, [&](std::size_t b, std::size_t e, int) { after += static_cast<int>(e - b); });
  EXPECT_EQ(after, 18);
}

}  // namespace
}  // namespace lhmp::nn
