// The bounded job queue and the worker pool. HTTP handlers only touch it through short,
// non-blocking calls (submit, cancel, live state); workers run the engine through run_job's
// RunControl, keep each running job's progress in memory for status and long-poll, and write it
// to the database at most every `progress_interval_s` or on a stage change.
//
// Queue semantics: FIFO by submission; `queue_limit` bounds the jobs waiting (not the running
// ones); a submission beyond it is refused (429) and stores nothing. Jobs recovered at start-up
// are all queued, even beyond the limit, since they were accepted already.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/job_runner.hpp"
#include "server/metrics.hpp"
#include "server/store.hpp"

namespace shearbox::server {

// What a worker calls to run a job; run_job in production, a stand-in in some tests.
using JobRunner =
    std::function<std::optional<JobOutput>(const JobSpec&, const RunControl&, int threads)>;

enum class ShutdownPolicy {
  requeue,  // cancel running jobs; they go back to queued (attempt + 1) and run after a restart
  finish,   // let running jobs finish (stop taking queued ones), then stop
};

struct ManagerConfig {
  int workers = 1;
  int threads_per_job = 0;  // 0: the spec's numerics.threads
  // Cores the running jobs may use together (0: all of the machine's). A job takes as many as it
  // has engine threads, in queue order: small jobs run side by side, a large one alone.
  int cores = 0;
  SpecimenCache* specimen_cache = nullptr;  // consolidated specimens shared by the jobs
  std::size_t queue_limit = 64;
  double progress_interval_s = 0.5;
  ShutdownPolicy shutdown = ShutdownPolicy::requeue;
  JobLimits limits;
  JobRunner runner;  // empty: run_job
};

// The in-memory state of a queued or running job.
struct LiveJob {
  std::string status;  // "queued" or "running"
  std::string stage;   // empty until the engine reports
  double fraction = 0.0;
  double displacement_mm = 0.0;
  double overall_fraction = 0.0;
  std::optional<double> eta_s;
  bool cancel_requested = false;
};

class JobManager {
 public:
  JobManager(Store& store, Metrics& metrics, ManagerConfig config);
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Queues the recovered jobs and starts the workers.
  void start(const std::vector<std::string>& queued_ids);

  enum class SubmitResult { created, replayed, conflict, full, stopping };
  // Admission, atomic with respect to other submissions: an Idempotency-Key seen before returns
  // that job (replayed, or conflict when its request differs); a full queue refuses; otherwise
  // the row is committed to the database, then queued; `stopping` once shutdown has begun. `row` is
  // updated to the stored job.
  SubmitResult submit(JobRow& row);
  // The same for a series: its Idempotency-Key (series' own key space), room in the queue for
  // every job, then the series and all its jobs in one transaction, then queued in order.
  // `series` and `jobs` are updated to the stored ones on a replay.
  SubmitResult submit_series(SeriesRow& series, std::vector<JobRow>& jobs);

  enum class CancelResult { cancelled, cancelling, finished, not_found };
  // A queued job is cancelled at once; a running one is flagged and stops within the engine's
  // cancel poll (cancelling); `finished` for a job that had already ended.
  CancelResult cancel(const std::string& id);

  // A job's in-memory state. Read it before the job's row: a worker writes the end of a job to
  // the database before dropping its live state.
  std::optional<LiveJob> live(const std::string& id) const;
  std::map<std::string, LiveJob> live_all() const;
  // Blocks until the job's status or stage differs from the given ones, the job leaves memory
  // (it finished), the deadline passes or the manager stops.
  void wait_for_change(const std::string& id, const std::string& status, const std::string& stage,
                       std::chrono::steady_clock::time_point deadline) const;

  // The same for several jobs: returns once one of them differs from its given (status, stage).
  void wait_for_any_change(const std::map<std::string, std::pair<std::string, std::string>>& seen,
                           std::chrono::steady_clock::time_point deadline) const;

  std::size_t queue_depth() const;
  std::size_t queue_limit() const { return config_.queue_limit; }
  int running() const;
  int workers() const { return config_.workers; }
  int workers_alive() const { return alive_.load(); }

  // Stops taking work and applies the shutdown policy; joins the workers. Idempotent.
  void shutdown();

 private:
  void work();
  // After a job of a series has failed: the series cannot give an envelope, so its other
  // queued or running jobs are cancelled (docs/SERVICE.md "Series").
  void cancel_rest_of_series(const std::string& failed_id);
  void run_one(const std::string& id, const std::shared_ptr<std::atomic<bool>>& cancel,
               std::uint64_t ticket);
  // The steps of run_one. A job leaving the queue: its row (none when deleted meanwhile), its
  // spec and the cores it takes, or the problem of a stored spec that no longer validates.
  struct Claim {
    std::optional<JobRow> row;
    JobSpec spec;
    int cores = 0;
    std::optional<nlohmann::json> invalid;
  };
  Claim load_job(const std::string& id, std::uint64_t ticket);
  // Marks the job running in the database and in memory; false when it was cancelled meanwhile.
  bool start_running(const std::string& id, const JobRow& row);
  // How the run ended: failed with a problem document; stopped (cancelled, or requeued by a
  // shutdown); succeeded, with every result section and the summary in one transaction.
  void store_failure(const std::string& id, const nlohmann::json& problem);
  void store_stopped(const std::string& id, const JobRow& row);
  void store_success(const std::string& id, const JobOutput& out,
                     std::chrono::steady_clock::time_point t0);
  // Waits for the ticket's turn and `cores` free cores (false if the manager stops first), takes
  // them, and passes the turn on. release_cores gives them back.
  bool acquire_cores(std::uint64_t ticket, int cores);
  void release_cores(int cores);

  Store& store_;
  Metrics& metrics_;
  ManagerConfig config_;
  std::mutex admission_;  // serialises submit() (idempotency check, room check, insert)
  mutable std::mutex mutex_;
  mutable std::condition_variable work_cv_;     // queue not empty, or stopping
  mutable std::condition_variable changed_cv_;  // a job's status or stage changed
  std::deque<std::string> queue_;
  std::map<std::string, LiveJob> live_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> cancel_flags_;  // running jobs
  bool stopping_ = false;
  // Core budget: tickets are handed out as jobs leave the queue and served in that order.
  int free_cores_ = 0;
  std::uint64_t next_ticket_ = 0, serving_ticket_ = 0;
  std::condition_variable cores_cv_;
  std::atomic<int> alive_{0};
  std::vector<std::thread> threads_;
};

}  // namespace shearbox::server
