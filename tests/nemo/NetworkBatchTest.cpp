// Network::forward() and backward() check their batch before any work, naming the field; the
// three parts compose to the same output whatever the batch layout (shared vs per-sample times).

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Network.hpp"

namespace {

using lhmp::InvalidArgument;
using lhmp::nemo::Network;
using lhmp::nemo::NetworkConfig;
using Net = Network<double>;

NetworkConfig tiny() {
  NetworkConfig c;
  c.grid_height = 3;
  c.grid_width = 4;
  c.grid_features = 3;
  c.spatial_hidden = 6;
  c.spatial_out = 5;
  c.siren_hidden = 7;
  c.components = 2;
  return c;
}

void expectRejected(const Net& net, const double* p, const Net::Batch& b, const std::string& what) {
  Net::Workspace ws;
  try {
    net.forward(p, b, ws);
    ADD_FAILURE() << "accepted a batch with bad " << what;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(NetworkBatch, ForwardRejectsInconsistentBatchesNamingTheField) {
  const Net net(tiny());
  std::vector<double> p(net.numParams());
  std::mt19937_64 rng(7);
  net.initialise(p.data(), rng);
  const std::vector<double> x{0.1, -0.2}, y{0.3, 0.4}, tau{0.5, 0.6};
  const std::vector<int> index{0, 1};
  const std::vector<int> bad_index{0, 2};
  Net::Batch ok{x.data(), y.data(), 2, tau.data(), 2, nullptr, nullptr};
  Net::Workspace ws;
  EXPECT_NO_THROW(net.forward(p.data(), ok, ws));
  EXPECT_EQ(ws.out.rows(), net.outputDim());
  EXPECT_EQ(ws.out.cols(), 2);

  expectRejected(net, nullptr, ok, "params");
  Net::Batch b = ok;
  b.n = -1;
  expectRejected(net, p.data(), b, "n = -1");
  b = ok;
  b.x_hat = nullptr;
  expectRejected(net, p.data(), b, "x_hat");
  b = ok;
  b.tau = nullptr;
  expectRejected(net, p.data(), b, "tau");
  b = ok;
  b.n_times = 0;
  expectRejected(net, p.data(), b, "n_times = 0");
  b = ok;
  b.n_times = 1;  // one time column but no index to share it
  expectRejected(net, p.data(), b, "n_times = 1");
  b = ok;
  b.time_index = bad_index.data();
  expectRejected(net, p.data(), b, "time_index[1] = 2");
  b = ok;
  const std::vector<double> masks(lhmp::nemo::kDropoutSites * 2, 1.0);
  b.time_index = index.data();
  b.dropout_masks = masks.data();
  expectRejected(net, p.data(), b, "dropout_masks");
  // An empty batch is fine, with or without pointers.
  EXPECT_NO_THROW(net.forward(p.data(), Net::Batch{}, ws));
}

TEST(NetworkBatch, SharedTimeColumnGivesTheSameOutputAsPerSampleTimes) {
  const Net net(tiny());
  std::vector<double> p(net.numParams());
  std::mt19937_64 rng(11);
  net.initialise(p.data(), rng);
  const std::vector<double> x{0.1, -0.7, 0.9}, y{0.3, 0.4, -1.0};
  const std::vector<double> per_sample{0.25, 0.25, 0.25}, shared{0.25};
  const std::vector<int> index{0, 0, 0};
  Net::Workspace a, b;
  net.forward(p.data(), {x.data(), y.data(), 3, per_sample.data(), 3, nullptr, nullptr}, a);
  net.forward(p.data(), {x.data(), y.data(), 3, shared.data(), 1, index.data(), nullptr}, b);
  // The same arithmetic per column; Eigen may block the SIREN product differently for 1 and 3
  // columns, so allow double rounding.
  ASSERT_EQ(a.out.cols(), b.out.cols());
  EXPECT_LT((a.out - b.out).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(NetworkBatch, BackwardNeedsTheForwardOfTheSameBatch) {
  const Net net(tiny());
  std::vector<double> p(net.numParams()), grad(net.numParams(), 0.0);
  std::mt19937_64 rng(3);
  net.initialise(p.data(), rng);
  const std::vector<double> x{0.1, -0.2}, y{0.3, 0.4}, tau{0.5, 0.6};
  const std::vector<double> d_out(static_cast<std::size_t>(net.outputDim()) * 2, 1.0);
  Net::Batch bt{x.data(), y.data(), 2, tau.data(), 2, nullptr, nullptr};
  Net::Workspace ws;
  EXPECT_THROW(net.backward(p.data(), bt, ws, d_out.data(), grad.data()), InvalidArgument);
  net.forward(p.data(), bt, ws);
  EXPECT_THROW(net.backward(p.data(), bt, ws, nullptr, grad.data()), InvalidArgument);
  EXPECT_NO_THROW(net.backward(p.data(), bt, ws, d_out.data(), grad.data()));
}

}  // namespace
