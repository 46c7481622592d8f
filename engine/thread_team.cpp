#include "thread_team.hpp"

#include <algorithm>

namespace shearbox {

namespace {
// Spins briefly (the partner usually arrives within microseconds), then sleeps on the futex.
template <class T>
void wait_while_equal(const std::atomic<T>& a, T value) {
  for (int i = 0; i < 4000; ++i) {
    if (a.load(std::memory_order_acquire) != value) return;
#if defined(__x86_64__)
    __builtin_ia32_pause();
#endif
  }
  while (a.load(std::memory_order_acquire) == value) a.wait(value, std::memory_order_acquire);
}
}  // namespace

ThreadTeam::ThreadTeam(int threads) : size_(std::max(1, threads)) {
  for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t] { worker(t); });
}

ThreadTeam::~ThreadTeam() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadTeam::run(const std::function<void(int)>& fn) {
  if (size_ == 1) {
    fn(0);
    return;
  }
  job_ = &fn;
  finished_.store(0, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  fn(0);
  for (;;) {
    const int done = finished_.load(std::memory_order_acquire);
    if (done == size_ - 1) break;
    wait_while_equal(finished_, done);
  }
}

void ThreadTeam::worker(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    wait_while_equal(generation_, seen);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    (*job_)(t);
    finished_.fetch_add(1, std::memory_order_acq_rel);
    finished_.notify_all();
  }
}

void ThreadTeam::barrier() {
  if (size_ == 1) return;
  const std::uint64_t gen = barrier_generation_.load(std::memory_order_acquire);
  if (barrier_count_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    barrier_count_.store(0, std::memory_order_relaxed);
    barrier_generation_.fetch_add(1, std::memory_order_acq_rel);
    barrier_generation_.notify_all();
  } else {
    wait_while_equal(barrier_generation_, gen);
  }
}

}  // namespace shearbox
