// A fixed team of threads for the parallel passes of a step. The calling thread is member 0.
// Dispatch and join are spin-then-wait on atomics: a step at 10^4 particles lasts a few hundred
// microseconds, so a mutex/condition-variable hand-off (tens of microseconds) would cost too much.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace shearbox {

class ThreadTeam {
 public:
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return size_; }
  // Runs fn(t) for t = 0..size-1 (t = 0 on the caller) and returns when every member is done.
  // fn must not throw.
  void run(const std::function<void(int)>& fn);
  // Waits inside fn until every member has reached the same barrier.
  void barrier();

 private:
  void worker(int t);
  int size_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> finished_{0};
  std::atomic<int> barrier_count_{0};
  std::atomic<std::uint64_t> barrier_generation_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace shearbox
