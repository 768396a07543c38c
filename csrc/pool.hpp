// A persistent thread pool: workers spin on an epoch counter for a while, then sleep on a
// condition variable; run() hands out task indices through one atomic counter. No thread is
// started per call.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ASLB_PAUSE() _mm_pause()
#else
#define ASLB_PAUSE() std::this_thread::yield()
#endif

namespace aslb {

class ThreadPool {
 public:
  /// ``workers`` extra threads (the caller works too); ``spin_us`` [us] of spinning before a
  /// worker sleeps.
  explicit ThreadPool(int workers, double spin_us = 200.0) : spin_(spin_us * 1e-6) {
    for (int w = 0; w < workers; ++w) threads_.emplace_back([this] { loop(0); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_.store(true);
      epoch_.fetch_add(1);
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }

  /// Tasks run by the workers (not the caller) since the pool was made.
  long worker_tasks() const { return worker_tasks_.load(); }

  /// f(i) for i in [0, n), on the caller and the workers; returns when every task is done.
  void run(int n, const std::function<void(int)>& f) {
    if (threads_.empty() || n <= 1) {
      for (int i = 0; i < n; ++i) f(i);
      return;
    }
    Job job{&f, n};
    job_.store(&job);
    epoch_.fetch_add(1);
    if (sleepers_.load() > 0) {
      std::lock_guard<std::mutex> lk(m_);
      cv_.notify_all();
    }
    work(job, nullptr);
    while (job.done.load(std::memory_order_acquire) < n) ASLB_PAUSE();
    job_.store(nullptr);
    while (inside_.load() > 0) ASLB_PAUSE();
  }

 private:
  struct Job {
    const std::function<void(int)>* f;
    int n;
    std::atomic<int> next{0};
    std::atomic<int> done{0};
    Job(const std::function<void(int)>* f_, int n_) : f(f_), n(n_) {}
  };

  static void work(Job& job, std::atomic<long>* count) {
    for (;;) {
      const int i = job.next.fetch_add(1);
      if (i >= job.n) return;
      (*job.f)(i);
      if (count != nullptr) count->fetch_add(1, std::memory_order_relaxed);
      job.done.fetch_add(1, std::memory_order_release);
    }
  }

  // ``seen`` starts at the constructor's epoch (0): a pool destroyed before a worker first
  // runs still wakes it.
  void loop(std::uint64_t seen) {
    for (;;) {
      const auto t0 = std::chrono::steady_clock::now();
      int k = 0;
      while (epoch_.load() == seen) {
        ASLB_PAUSE();
        if (++k % 256 == 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
                spin_) {
          std::unique_lock<std::mutex> lk(m_);
          sleepers_.fetch_add(1);
          cv_.wait(lk, [&] { return epoch_.load() != seen || stop_.load(); });
          sleepers_.fetch_sub(1);
        }
      }
      seen = epoch_.load();
      if (stop_.load()) return;
      inside_.fetch_add(1);
      Job* job = job_.load();
      if (job != nullptr) work(*job, &worker_tasks_);
      inside_.fetch_sub(1);
    }
  }

  double spin_;
  std::vector<std::thread> threads_;
  std::atomic<Job*> job_{nullptr};
  std::atomic<std::uint64_t> epoch_{0};
  std::atomic<int> inside_{0};
  std::atomic<int> sleepers_{0};
  std::atomic<long> worker_tasks_{0};
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::condition_variable cv_;
};

}  // namespace aslb
