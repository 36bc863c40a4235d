// The communicator of `lhmp train --distributed` (apps/lhmp/Distributed.*) in a one-rank world
// (this process, not started by mpirun: MPI's singleton), and the trainer's account of its world
// (TrainResult::world_size, rank_train_samples) with that communicator and with a fake two-rank
// world of two threads whose sums meet at a barrier: a run that had two ranks says so, a run that
// fell back to one process says that.

#include <gtest/gtest.h>

#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <numeric>
#include <thread>
#include <vector>

#include "Distributed.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "support/NemoWorlds.hpp"

namespace lhmp::app {
namespace {

nemo::NemoConfig tinyConfig() {
  nemo::NemoConfig c = nemo::testing::tinyTrainingConfig();
  c.training.epochs = 2;
  c.training.threads = 1;
  return c;
}

std::vector<VelocitySample> corridor() {
  return nemo::testing::flowWorld(300, 21,
                                  [](double, double y, double) { return y > 0 ? 0.0 : 3.1; });
}

#if LHMP_HAVE_MPI

const nemo::Communicator& world() {
  // OpenMPI refuses to start as root unless told (the container's tests run as root).
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  return mpiWorld();
}

TEST(Distributed, OneProcessIsAWorldOfOneRank) {
  ASSERT_TRUE(mpiAvailable());
  const nemo::Communicator& c = world();
  EXPECT_EQ(c.rank, 0);
  EXPECT_EQ(c.size, 1);
  EXPECT_EQ(&c, &world()) << "one communicator per process";
  // A sum over one rank leaves the values as they are.
  std::vector<float> f = {1.5f, -2.0f, 3.25f};
  c.sum_floats(f.data(), f.size());
  EXPECT_EQ(f, (std::vector<float>{1.5f, -2.0f, 3.25f}));
  std::vector<double> d = {0.1, 1e300, -7.0};
  c.sum_doubles(d.data(), d.size());
  EXPECT_EQ(d, (std::vector<double>{0.1, 1e300, -7.0}));
}

// A distributed run in a world of one rank is a one-process run, and says so.
TEST(Distributed, ATrainingRunInAOneRankWorldReportsWorldSizeOne) {
  nemo::TrainRunOptions ro;
  ro.communicator = &world();
  const nemo::TrainResult r = nemo::train(tinyConfig(), corridor(), ro);
  EXPECT_EQ(r.world_size, 1);
  EXPECT_EQ(r.rank_train_samples, (std::vector<std::size_t>{r.train_samples}));
  const nemo::TrainResult alone = nemo::train(tinyConfig(), corridor());
  EXPECT_EQ(r.model.params, alone.model.params);
}

#else

TEST(Distributed, WithoutMpiTheCommunicatorIsAnErrorThatSaysSo) {
  EXPECT_FALSE(mpiAvailable());
  try {
    mpiWorld();
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("built without MPI"), std::string::npos) << e.what();
  }
}

#endif

// A world of `size` threads: every collective waits until all ranks have added their values, then
// hands each the total (in rank order, so every rank gets the same bits).
class FakeWorld {
 public:
  explicit FakeWorld(int size) : size_(size), parts_(size) {}

  nemo::Communicator communicator(int rank) {
    nemo::Communicator c;
    c.rank = rank;
    c.size = size_;
    c.sum_floats = [this, rank](float* d, std::size_t n) { sum(rank, d, n); };
    c.sum_doubles = [this, rank](double* d, std::size_t n) { sum(rank, d, n); };
    return c;
  }
  int collectives() const { return collectives_; }

 private:
  template <class T>
  void sum(int rank, T* data, std::size_t n) {
    std::unique_lock<std::mutex> lock(m_);
    parts_[rank].assign(data, data + n);
    const long gen = generation_;
    if (++arrived_ == size_) {
      total_.assign(n, 0.0);
      for (int r = 0; r < size_; ++r)
        for (std::size_t i = 0; i < n; ++i) total_[i] += static_cast<double>(parts_[r][i]);
      arrived_ = 0;
      ++generation_;
      ++collectives_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != gen; });
    }
    for (std::size_t i = 0; i < n; ++i) data[i] = static_cast<T>(total_[i]);
    // Nobody starts the next collective before everyone has read this one's total.
    if (++read_ == size_) {
      read_ = 0;
      ++read_generation_;
      cv_.notify_all();
    } else {
      const long rgen = read_generation_;
      cv_.wait(lock, [&] { return read_generation_ != rgen; });
    }
  }

  const int size_;
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::vector<double>> parts_;
  std::vector<double> total_;
  int arrived_ = 0, read_ = 0, collectives_ = 0;
  long generation_ = 0, read_generation_ = 0;
};

TEST(Distributed, ATwoRankWorldReportsItsSizeAndEveryRanksShare) {
  FakeWorld w(2);
  const nemo::Communicator c0 = w.communicator(0), c1 = w.communicator(1);
  const auto data = corridor();
  nemo::TrainResult r0, r1;
  std::thread t1([&] {
    nemo::TrainRunOptions ro;
    ro.communicator = &c1;
    r1 = nemo::train(tinyConfig(), data, ro);
  });
  {
    nemo::TrainRunOptions ro;
    ro.communicator = &c0;
    r0 = nemo::train(tinyConfig(), data, ro);
  }
  t1.join();
  EXPECT_GT(w.collectives(), 2);
  for (const auto* r : {&r0, &r1}) {
    EXPECT_EQ(r->world_size, 2);
    ASSERT_EQ(r->rank_train_samples.size(), 2u);
    // Training row j is rank j mod 2's: the shares differ by at most one and sum to the total.
    const std::size_t n = r->train_samples;
    EXPECT_EQ(r->rank_train_samples[0], (n + 1) / 2);
    EXPECT_EQ(r->rank_train_samples[1], n / 2);
  }
  EXPECT_EQ(r0.rank_train_samples, r1.rank_train_samples);
  EXPECT_EQ(r0.model.params, r1.model.params) << "both ranks took the same summed steps";
  // The same data in one process: one rank holding every row.
  const nemo::TrainResult alone = nemo::train(tinyConfig(), data);
  EXPECT_EQ(alone.world_size, 1);
  EXPECT_EQ(alone.rank_train_samples, (std::vector<std::size_t>{alone.train_samples}));
  EXPECT_EQ(alone.train_samples, r0.train_samples);
}

}  // namespace
}  // namespace lhmp::app
