// What the HTTP handlers call of JobManager (job_manager.hpp): submissions, cancellation, live
// state and long-poll waits, health figures, start and shutdown. job_worker.cpp has the workers.
#include "server/job_manager.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <thread>

#include "server/documents.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

JobManager::JobManager(Store& store, Metrics& metrics, ManagerConfig config)
    : store_(store), metrics_(metrics), config_(std::move(config)) {
  if (!config_.runner) {
    SpecimenCache* cache = config_.specimen_cache;
    config_.runner = [cache](const JobSpec& spec, const RunControl& control, int threads) {
      return run_job(spec, control, threads, cache);
    };
  }
  config_.workers = std::max(1, config_.workers);
  if (config_.cores <= 0)
    config_.cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  free_cores_ = config_.cores;
}

JobManager::~JobManager() { shutdown(); }

int JobManager::start() {
  const int recovered = store_.recover(config_.node, now_rfc3339());
  store_.watch([this](const std::string& id) { changed(id); });
  // Counted alive from their creation (a worker leaves the count when its loop ends), so health
  // is right at once after start-up.
  alive_ = config_.workers;
  for (int k = 0; k < config_.workers; ++k) threads_.emplace_back([this] { work(); });
  renewer_ = std::thread([this] { renew_loop(); });
  return recovered;
}

void JobManager::changed(const std::string& id) {
  bool held = false;
  {
    std::lock_guard lock(mutex_);
    ++generation_;
    held = held_.count(id) > 0;
    if (held) renew_now_ = true;  // perhaps a cancellation from another node: see it now
  }
  changed_cv_.notify_all();
  work_cv_.notify_all();
  if (held) renew_cv_.notify_all();
}

std::optional<JobManager::SubmitResult> JobManager::replay_of(JobRow& row) {
  if (!row.idempotency_key) return std::nullopt;
  std::optional<JobRow> old = store_.find_by_idempotency_key(*row.idempotency_key);
  if (!old) return std::nullopt;
  const bool same = old->body_hash == row.body_hash && old->request_json == row.request_json;
  row = *old;
  return same ? SubmitResult::replayed : SubmitResult::conflict;
}

JobManager::SubmitResult JobManager::submit(JobRow& row) {
  std::lock_guard admission(admission_);
  if (std::optional<SubmitResult> r = replay_of(row)) return *r;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return SubmitResult::stopping;
  }
  // Other nodes admit at the same time, so a burst on several nodes can pass the limit by a few
  // jobs; it bounds the backlog, it is not an exact quota (docs/SERVICE.md "Many nodes").
  if (store_.count_queued() >= static_cast<std::int64_t>(config_.queue_limit))
    return SubmitResult::full;
  try {
    store_.insert(row);  // committed (synchronous=FULL) before the caller answers 201
  } catch (const std::exception&) {
    // Another node took the same Idempotency-Key between our look-up and our insert: the
    // unique index refused ours, so the answer is theirs.
    if (std::optional<SubmitResult> r = replay_of(row)) {
      spdlog::info("job job_id={} idempotency_race=true", row.id);
      return *r;
    }
    throw;
  }
  changed(row.id);
  spdlog::info("job job_id={} transition=submitted->queued preset={} label=\"{}\"", row.id,
               row.preset.value_or("-"), row.label);
  return SubmitResult::created;
}

std::optional<JobManager::SubmitResult> JobManager::replay_of(SeriesRow& series,
                                                              std::vector<JobRow>& jobs) {
  if (!series.idempotency_key) return std::nullopt;
  std::optional<SeriesRow> old = store_.find_series_by_idempotency_key(*series.idempotency_key);
  if (!old) return std::nullopt;
  const bool same = old->body_hash == series.body_hash && old->request_json == series.request_json;
  series = *old;
  jobs = store_.series_jobs(series.id);
  return same ? SubmitResult::replayed : SubmitResult::conflict;
}

JobManager::SubmitResult JobManager::submit_series(SeriesRow& series, std::vector<JobRow>& jobs) {
  std::lock_guard admission(admission_);
  if (std::optional<SubmitResult> r = replay_of(series, jobs)) return *r;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return SubmitResult::stopping;
  }
  if (store_.count_queued() + static_cast<std::int64_t>(jobs.size()) >
      static_cast<std::int64_t>(config_.queue_limit))
    return SubmitResult::full;
  try {
    store_.insert_series(series, jobs);  // committed, all jobs with it, before the 201
  } catch (const std::exception&) {
    if (std::optional<SubmitResult> r = replay_of(series, jobs)) return *r;  // as submit()
    throw;
  }
  changed(series.id);
  spdlog::info("series series_id={} transition=submitted->queued jobs={} preset={} label=\"{}\"",
               series.id, jobs.size(), series.preset.value_or("-"), series.label);
  return SubmitResult::created;
}

void JobManager::cancel_rest_of_series(const std::string& failed_id) {
  const std::optional<JobRow> row = store_.get(failed_id);
  if (!row || row->status != "failed" || !row->series_id) return;
  for (const JobRow& other : store_.series_jobs(*row->series_id))
    if (other.id != failed_id && (other.status == "queued" || other.status == "running")) {
      cancel(other.id);
      spdlog::info("job job_id={} cancel_reason=series_job_failed failed_job_id={}", other.id,
                   failed_id);
    }
}

JobManager::CancelResult JobManager::cancel(const std::string& id) {
  // The database decides: a queued job (claimed here or not) ends at once, a running one is
  // flagged for the node that runs it, which may be another.
  switch (store_.request_cancel(id, now_rfc3339())) {
    case Store::CancelRequest::not_found:
      return CancelResult::not_found;
    case Store::CancelRequest::finished:
      return CancelResult::finished;
    case Store::CancelRequest::cancelled: {
      {
        std::lock_guard lock(mutex_);
        // A job claimed here and waiting for cores: its worker drops it.
        if (const auto it = held_.find(id); it != held_.end()) it->second->cancel = true;
      }
      cores_cv_.notify_all();
      changed(id);
      spdlog::info("job job_id={} transition=queued->cancelled", id);
      return CancelResult::cancelled;
    }
    case Store::CancelRequest::requested: {
      // Running here: stop the engine now rather than at the next renewal (which would pass it
      // on the same way, as for a cancellation asked on another node).
      std::lock_guard lock(mutex_);
      if (const auto it = held_.find(id); it != held_.end() && !it->second->lost)
        stop_for_user(*it->second);
      break;
    }
  }
  changed(id);
  spdlog::info("job job_id={} cancel_requested=true", id);
  return CancelResult::cancelling;
}

std::optional<LiveJob> JobManager::live(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = held_.find(id);
  if (it == held_.end()) return std::nullopt;
  return it->second->live;
}

std::map<std::string, LiveJob> JobManager::live_all() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, LiveJob> out;
  for (const auto& [id, h] : held_) out.emplace(id, h->live);
  return out;
}

JobManager::Shown JobManager::shown(const JobRow& row, const std::optional<LiveJob>& live) {
  if (live && !is_terminal(row.status)) return {live->status, live->stage};
  return {row.status, row.stage.value_or("")};
}

std::optional<JobManager::Shown> JobManager::shown_now(const std::string& id) const {
  const std::optional<LiveJob> l = live(id);  // before the row, as the routes read them
  const std::optional<JobRow> row = store_.get(id);
  if (!row || is_terminal(row->status)) return std::nullopt;
  return shown(*row, l);
}

void JobManager::wait_for_change(const std::map<std::string, Shown>& seen,
                                 Clock::time_point deadline) const {
  const auto poll = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.idle_poll_s));
  for (;;) {
    std::uint64_t generation = 0;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      generation = generation_;
    }
    for (const auto& [id, state] : seen) {
      const std::optional<Shown> now = shown_now(id);
      if (!now || *now != state) return;
    }
    std::unique_lock lock(mutex_);
    const Clock::time_point until = std::min(deadline, Clock::now() + poll);
    changed_cv_.wait_until(lock, until, [&] { return stopping_ || generation_ != generation; });
    if (Clock::now() >= deadline) return;
  }
}

std::size_t JobManager::queue_depth() const {
  return static_cast<std::size_t>(store_.count_queued());
}

int JobManager::running() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(held_.begin(), held_.end(), [](const auto& h) {
    return h.second->live.status == "running";
  }));
}

std::vector<std::string> JobManager::running_ids() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  for (const auto& [id, h] : held_)
    if (h->live.status == "running") ids.push_back(id);
  return ids;
}

void JobManager::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty() && !renewer_.joinable()) return;
    stopping_ = true;
    if (config_.shutdown == ShutdownPolicy::requeue)
      for (auto& [id, h] : held_) h->cancel = true;
  }
  work_cv_.notify_all();
  changed_cv_.notify_all();
  cores_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  // The renewer last: the leases of jobs that finish (finish policy) are renewed to the end.
  {
    std::lock_guard lock(mutex_);
    renewer_stopping_ = true;
  }
  renew_cv_.notify_all();
  if (renewer_.joinable()) renewer_.join();
  store_.watch({});  // the store outlives this manager: its listener must not call into it
}

}  // namespace shearbox::server
