#pragma once
// lhmp::nn — a persistent pool of std::threads running parallelChunks-style loops. Training issues
// two parallel loops per mini-batch (thousands per epoch); starting threads for each costs more
// than the work on this machine, so the trainers (NeMo's, the forecaster's) keep their workers. The
// split into chunks is the one of lhmp::parallelChunks (contiguous, one per thread, depending only
// on n and the thread count), so results are deterministic for a thread count. Mutex + condition
// variables only (TSan-clean).

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lhmp::nn {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) : threads_(threads < 1 ? 1 : threads) {
    errors_.resize(threads_);
    for (int i = 1; i < threads_; ++i) workers_.emplace_back([this, i] { loop(i); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lk(mu_);
      stop_ = true;
      ++generation_;
    }
    start_.notify_all();
    for (auto& t : workers_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return threads_; }

  /// Calls body(begin, end, thread_index) on contiguous chunks of [0, n), one per thread; the
  /// calling thread runs chunk 0. Rethrows the first exception after all chunks finished.
  void run(std::size_t n, const std::function<void(std::size_t, std::size_t, int)>& body) {
    const int t = static_cast<int>(std::min<std::size_t>(threads_, std::max<std::size_t>(n, 1)));
    if (t == 1 || n < 2) {
      body(0, n, 0);
      return;
    }
    {
      std::lock_guard<std::mutex> lk(mu_);
      body_ = &body;
      n_ = n;
      active_ = t;
      chunk_ = (n + t - 1) / t;
      pending_ = t - 1;
      ++generation_;
    }
    start_.notify_all();
    runChunk(0);
    std::unique_lock<std::mutex> lk(mu_);
    done_.wait(lk, [this] { return pending_ == 0; });
    body_ = nullptr;
    for (auto& e : errors_)
      if (e) {
        const std::exception_ptr x = e;
        for (auto& r : errors_) r = nullptr;
        std::rethrow_exception(x);
      }
  }

 private:
  void runChunk(int i) {
    const std::size_t b = std::min(n_, i * chunk_), e = std::min(n_, b + chunk_);
    try {
      if (b < e) (*body_)(b, e, i);
    } catch (...) {
      errors_[i] = std::current_exception();
    }
  }
  void loop(int i) {
    std::size_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lk(mu_);
        start_.wait(lk, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        if (i >= active_) continue;
      }
      runChunk(i);
      std::lock_guard<std::mutex> lk(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  const int threads_;
  std::vector<std::thread> workers_;
  std::vector<std::exception_ptr> errors_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t, std::size_t, int)>* body_ = nullptr;
  std::size_t n_ = 0, chunk_ = 0, generation_ = 0;
  int active_ = 0, pending_ = 0;
  bool stop_ = false;
};

}  // namespace lhmp::nn
