// The workers of one node and what HTTP handlers ask of them. The queue is the database's jobs
// table (store.hpp, "the queue"), shared by every node on it: a worker claims the oldest free
// queued job, holds its lease (renewed by this node's renewer thread, which also reaps the
// expired leases of dead nodes), runs the engine through run_job's RunControl, and writes the end
// fenced by its lease. Handlers only make short calls (submit, cancel, live state); each held
// job's progress is kept in memory for status and long-poll, and written to the database at most
// every `progress_interval_s` or on a stage change, which is what other nodes show.
//
// Queue semantics: FIFO by submission across all nodes; `queue_limit` bounds the jobs waiting in
// the database (not the running ones); a submission beyond it is refused (429) and stores
// nothing. Idle workers and long-polls wake on the store's announcements (watch), with a slow
// poll behind them in case one is lost.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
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
  // This node's name in the jobs' lease_node, /v1/health and /metrics; unique among the nodes on
  // one database (default: host name and process id, cli/serve_command.cpp).
  std::string node = "local";
  // A lease lasts this long past its last renewal; renewed every third of it. A dead node's jobs
  // run again this long after its last renewal.
  double lease_s = 10.0;
  // Idle workers and waits look at the database at least this often, even with no announcement.
  double idle_poll_s = 5.0;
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

  // Takes back this node's leases from an earlier life and expired ones (returns how many
  // running jobs went back to the queue), listens for other nodes' changes, starts the workers
  // and the renewer.
  int start();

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

  // The in-memory state of a job this node holds. Read it before the job's row: a worker writes
  // the end of a job to the database before dropping its live state.
  std::optional<LiveJob> live(const std::string& id) const;
  std::map<std::string, LiveJob> live_all() const;

  // A job's (status, stage) as its status document shows it: the live state of this node's job
  // while it is unfinished, else the row's.
  using Shown = std::pair<std::string, std::string>;
  static Shown shown(const JobRow& row, const std::optional<LiveJob>& live);
  // Blocks until one of the jobs shows another (status, stage) than `seen` (on any node), one
  // has ended or gone, the deadline passes or the manager stops.
  void wait_for_change(const std::map<std::string, Shown>& seen,
                       std::chrono::steady_clock::time_point deadline) const;

  // Jobs waiting in the database, on every node.
  std::size_t queue_depth() const;
  std::size_t queue_limit() const { return config_.queue_limit; }
  // This node's running jobs.
  int running() const;
  std::vector<std::string> running_ids() const;
  const std::string& node() const { return config_.node; }
  int workers() const { return config_.workers; }
  int workers_alive() const { return alive_.load(); }

  // Stops taking work and applies the shutdown policy; joins the workers. Idempotent.
  void shutdown();

 private:
  // The stored job or series of a submission's Idempotency-Key (replayed when the request is the
  // same, conflict when not), nullopt when the key is new or absent. `row` / `series` and `jobs`
  // become the stored ones.
  std::optional<SubmitResult> replay_of(JobRow& row);
  std::optional<SubmitResult> replay_of(SeriesRow& series, std::vector<JobRow>& jobs);
  // What this node holds of a job it claimed: one per claim. A node can claim a job again while
  // an earlier worker of its own still runs it under a lease that was reaped; each worker keeps
  // its own Held, and held_ names the newest.
  struct Held {
    LiveJob live;  // live and lost under mutex_
    JobLease lease;
    std::atomic<bool> cancel{false};
    bool lost = false;  // a renewal found the lease gone: write nothing more
  };
  using HeldPtr = std::shared_ptr<Held>;
  void work();
  // Waits for the ticket's turn, then for a job, and claims it (the turn stays with the caller);
  // nullopt once the manager stops, with the turn passed on.
  struct Claimed {
    JobRow row;
    HeldPtr held;
  };
  std::optional<Claimed> claim_in_turn(std::uint64_t ticket);
  void pass_turn(std::uint64_t ticket);
  // Renews every held lease every third of lease_s (or at once when poked), passes on
  // cancellations from other nodes, and reaps expired leases.
  void renew_loop();
  void renew_all();
  // A user's cancellation reaches a job this node runs: the engine stops at its next check, and
  // the run ends cancelled. Under mutex_.
  static void stop_for_user(Held& held);
  // Something changed (here, or announced by another node): wake long-polls and idle workers.
  void changed(const std::string& id);
  // After a job of a series has failed: the series cannot give an envelope, so its other
  // queued or running jobs are cancelled (docs/SERVICE.md "Series").
  void cancel_rest_of_series(const std::string& failed_id);
  void run_one(const JobRow& row, Held& held, std::uint64_t ticket);
  // The steps of run_one. A claimed job: its spec and the cores it takes, or the problem of a
  // stored spec that no longer validates.
  struct Claim {
    JobSpec spec;
    int cores = 0;
    std::optional<nlohmann::json> invalid;
  };
  Claim load_job(const JobRow& row) const;
  // Marks the job running in the database and in memory; false when it was cancelled meanwhile
  // or the lease was lost.
  bool start_running(const JobRow& row, Held& held);
  // How the run ended: failed with a problem document; stopped (cancelled, requeued by a
  // shutdown, or the lease lost); succeeded, with every result section and the summary in one
  // transaction. Each is fenced by the lease.
  void store_failure(const std::string& id, const JobLease& lease, const nlohmann::json& problem);
  void store_stopped(const std::string& id, Held& held, std::int64_t attempt);
  void store_success(const std::string& id, const JobLease& lease, const JobOutput& out,
                     std::chrono::steady_clock::time_point t0);
  // Waits for `cores` free cores while holding the turn (false if the manager stops or the job
  // is cancelled first), takes them, and passes the turn on. release_cores gives them back.
  bool acquire_cores(std::uint64_t ticket, int cores, const std::atomic<bool>& cancel);
  void release_cores(int cores);
  // The (status, stage) a job shows now, read from memory or the database; nullopt once ended.
  std::optional<Shown> shown_now(const std::string& id) const;

  Store& store_;
  Metrics& metrics_;
  ManagerConfig config_;
  std::mutex admission_;  // serialises submit() (idempotency check, room check, insert)
  mutable std::mutex mutex_;
  mutable std::condition_variable work_cv_;     // something may be queued, or stopping
  mutable std::condition_variable changed_cv_;  // a job's status or stage changed (generation_)
  std::condition_variable renew_cv_;            // poke the renewer (a cancellation announced)
  std::uint64_t generation_ = 0;                // bumped by every change
  std::map<std::string, HeldPtr> held_;         // the jobs this node claimed, the newest claim
  bool stopping_ = false, renewer_stopping_ = false, renew_now_ = false;
  // Core budget: tickets are handed out as workers go for a job and served in that order.
  int free_cores_ = 0;
  std::uint64_t next_ticket_ = 0, serving_ticket_ = 0;
  std::condition_variable cores_cv_;
  std::atomic<int> alive_{0};
  std::vector<std::thread> threads_;
  std::thread renewer_;
};

}  // namespace shearbox::server
