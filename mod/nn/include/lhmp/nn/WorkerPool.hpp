#pragma once
// lhmp::nn — a persistent pool of std::threads running parallelChunks-style loops. Training issues
// two parallel loops per mini-batch (thousands per epoch); starting threads for each costs more
// than the work on this machine, so the trainers (NeMo's, the forecaster's) keep their workers. The
// split into chunks is the one of lhmp::parallelChunks (contiguous, one per thread, depending only
// on n and the thread count), so results are deterministic for a thread count. Mutex + condition
// variables only (TSan-clean).
//
// run() hands chunk i to thread i. runBalanced() makes the same chunks, but whichever thread is
// free takes the next one (the calling thread included): on a shared machine a worker that the
// scheduler has not woken yet delays nothing it has not started, where run() waits for it. The
// body gets the chunk's index in place of the thread's, so state kept per chunk index gives
// results that do not depend on which thread ran a chunk.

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
    dispatch(n, body, false);
  }

  /// The chunks of run(n, body), each called as body(begin, end, chunk_index) by whichever thread
  /// takes it first (the calling thread takes chunks too). Returns when every chunk finished;
  /// rethrows the first exception (by chunk index).
  void runBalanced(std::size_t n, const std::function<void(std::size_t, std::size_t, int)>& body) {
    dispatch(n, body, true);
  }

 private:
  void dispatch(std::size_t n, const std::function<void(std::size_t, std::size_t, int)>& body,
                bool balanced) {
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
      balanced_ = balanced;
      next_ = balanced ? 0 : t;  // balanced: chunks still to take; run(): none (fixed owners)
      pending_ = balanced ? t : t - 1;
      ++generation_;
    }
    start_.notify_all();
    if (balanced)
      takeChunks();
    else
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
  void runChunk(int i) {
    const std::size_t b = std::min(n_, i * chunk_), e = std::min(n_, b + chunk_);
    try {
      if (b < e) (*body_)(b, e, i);
    } catch (...) {
      errors_[i] = std::current_exception();
    }
  }
  // Balanced runs: take and run chunks until none is left; each finished chunk counts down.
  void takeChunks() {
    for (;;) {
      int i = 0;
      {
        std::lock_guard<std::mutex> lk(mu_);
        if (next_ >= active_) return;
        i = next_++;
      }
      runChunk(i);
      std::lock_guard<std::mutex> lk(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
  void loop(int i) {
    std::size_t seen = 0;
    for (;;) {
      bool balanced = false;
      {
        std::unique_lock<std::mutex> lk(mu_);
        start_.wait(lk, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        balanced = balanced_;
        if (!balanced && i >= active_) continue;
      }
      if (balanced) {
        // A worker that wakes late finds no chunk left (next_ is read under the lock, and the
        // caller returns only after every taken chunk finished), so it never touches a finished
        // run's body.
        takeChunks();
        continue;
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
  int active_ = 0, pending_ = 0, next_ = 0;
  bool stop_ = false, balanced_ = false;
};

}  // namespace lhmp::nn
