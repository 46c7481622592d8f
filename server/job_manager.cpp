#include "server/job_manager.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <thread>

#include "api/parameter_list.hpp"
#include "api/problem.hpp"
#include "server/run_eta.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// The key parameters of a succeeded job, shown in its status document: those the parameter list
// marks for the summary.
json summary_of(const json& parameters) {
  json s = json::object();
  if (!parameters.is_object()) return s;
  for (const ParameterInfo& p : parameter_list())
    if (p.shown == ParameterShown::summary && parameters.contains(p.name))
      s[p.name] = parameters[p.name];
  return s;
}

double number_or(const json& j, const char* name, double fallback) {
  if (!j.is_object() || !j.contains(name) || !j[name].is_number()) return fallback;
  return j[name].get<double>();
}

}  // namespace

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

void JobManager::start(const std::vector<std::string>& queued_ids) {
  {
    std::lock_guard lock(mutex_);
    for (const std::string& id : queued_ids) {
      queue_.push_back(id);
      live_[id].status = "queued";
    }
  }
  // Counted alive from their creation (a worker leaves the count when its loop ends), so health
  // is right at once after start-up.
  alive_ = config_.workers;
  for (int k = 0; k < config_.workers; ++k) threads_.emplace_back([this] { work(); });
}

JobManager::SubmitResult JobManager::submit(JobRow& row) {
  std::lock_guard admission(admission_);
  if (row.idempotency_key) {
    if (std::optional<JobRow> old = store_.find_by_idempotency_key(*row.idempotency_key)) {
      const bool same = old->body_hash == row.body_hash && old->request_json == row.request_json;
      row = *old;
      return same ? SubmitResult::replayed : SubmitResult::conflict;
    }
  }
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return SubmitResult::stopping;
    if (queue_.size() >= config_.queue_limit) return SubmitResult::full;
  }
  store_.insert(row);  // committed (synchronous=FULL) before the caller answers 201
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(row.id);
    live_[row.id].status = "queued";
  }
  work_cv_.notify_one();
  spdlog::info("job job_id={} transition=submitted->queued preset={} label=\"{}\"", row.id,
               row.preset.value_or("-"), row.label);
  return SubmitResult::created;
}

JobManager::SubmitResult JobManager::submit_series(SeriesRow& series, std::vector<JobRow>& jobs) {
  std::lock_guard admission(admission_);
  if (series.idempotency_key) {
    if (std::optional<SeriesRow> old =
            store_.find_series_by_idempotency_key(*series.idempotency_key)) {
      const bool same =
          old->body_hash == series.body_hash && old->request_json == series.request_json;
      series = *old;
      jobs = store_.series_jobs(series.id);
      return same ? SubmitResult::replayed : SubmitResult::conflict;
    }
  }
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return SubmitResult::stopping;
    if (queue_.size() + jobs.size() > config_.queue_limit) return SubmitResult::full;
  }
  store_.insert_series(series, jobs);  // committed, all jobs with it, before the 201
  {
    std::lock_guard lock(mutex_);
    for (const JobRow& j : jobs) {
      queue_.push_back(j.id);
      live_[j.id].status = "queued";
    }
  }
  work_cv_.notify_all();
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
  std::unique_lock lock(mutex_);
  const auto it = live_.find(id);
  if (it == live_.end()) {
    lock.unlock();
    return store_.get(id) ? CancelResult::finished : CancelResult::not_found;
  }
  if (it->second.status == "queued") {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    // Still under the lock, so no worker can take the job between the two steps.
    store_.mark_cancelled(id, now_rfc3339());
    live_.erase(it);
    lock.unlock();
    changed_cv_.notify_all();
    spdlog::info("job job_id={} transition=queued->cancelled", id);
    return CancelResult::cancelled;
  }
  it->second.cancel_requested = true;
  if (const auto f = cancel_flags_.find(id); f != cancel_flags_.end()) f->second->store(true);
  spdlog::info("job job_id={} cancel_requested=true", id);
  return CancelResult::cancelling;
}

std::optional<LiveJob> JobManager::live(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = live_.find(id);
  if (it == live_.end()) return std::nullopt;
  return it->second;
}

std::map<std::string, LiveJob> JobManager::live_all() const {
  std::lock_guard lock(mutex_);
  return live_;
}

void JobManager::wait_for_change(const std::string& id, const std::string& status,
                                 const std::string& stage, Clock::time_point deadline) const {
  std::unique_lock lock(mutex_);
  changed_cv_.wait_until(lock, deadline, [&] {
    if (stopping_) return true;
    const auto it = live_.find(id);
    return it == live_.end() || it->second.status != status || it->second.stage != stage;
  });
}

void JobManager::wait_for_any_change(
    const std::map<std::string, std::pair<std::string, std::string>>& seen,
    Clock::time_point deadline) const {
  std::unique_lock lock(mutex_);
  changed_cv_.wait_until(lock, deadline, [&] {
    if (stopping_) return true;
    for (const auto& [id, state] : seen) {
      const auto it = live_.find(id);
      if (it == live_.end() || it->second.status != state.first || it->second.stage != state.second)
        return true;
    }
    return false;
  });
}

std::size_t JobManager::queue_depth() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

int JobManager::running() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(cancel_flags_.size());
}

void JobManager::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    if (config_.shutdown == ShutdownPolicy::requeue)
      for (auto& [id, flag] : cancel_flags_) flag->store(true);
  }
  work_cv_.notify_all();
  changed_cv_.notify_all();
  cores_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

void JobManager::work() {
  for (;;) {
    std::string id;
    std::uint64_t ticket = 0;
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    {
      std::unique_lock lock(mutex_);
      work_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) break;
      id = queue_.front();
      queue_.pop_front();
      cancel_flags_[id] = cancel;  // "running" once it has its cores (run_one)
      ticket = next_ticket_++;
    }
    changed_cv_.notify_all();
    try {
      run_one(id, cancel, ticket);
      cancel_rest_of_series(id);
    } catch (const std::exception& e) {
      // Only the database can throw here (a disk error); the job stays as the database has it
      // and a restart finds it.
      spdlog::error("job job_id={} worker_error=\"{}\"", id, e.what());
    }
    {
      std::lock_guard lock(mutex_);
      live_.erase(id);
      cancel_flags_.erase(id);
    }
    changed_cv_.notify_all();
  }
  --alive_;
}

bool JobManager::acquire_cores(std::uint64_t ticket, int cores) {
  std::unique_lock lock(mutex_);
  cores_cv_.wait(lock,
                 [&] { return stopping_ || (serving_ticket_ == ticket && free_cores_ >= cores); });
  if (serving_ticket_ == ticket) {
    ++serving_ticket_;  // the turn passes on even if this job does not run
    if (!stopping_) free_cores_ -= cores;
  }
  const bool ok = !stopping_;
  lock.unlock();
  cores_cv_.notify_all();
  return ok;
}

void JobManager::release_cores(int cores) {
  {
    std::lock_guard lock(mutex_);
    free_cores_ += cores;
  }
  cores_cv_.notify_all();
}

JobManager::Claim JobManager::load_job(const std::string& id, std::uint64_t ticket) {
  Claim c;
  try {
    c.row = store_.get(id);
  } catch (...) {
    acquire_cores(ticket, 0);  // a disk error must not stall the tickets behind this one
    throw;
  }
  if (!c.row) return c;
  try {
    c.spec = parse_stored_job_spec(json::parse(c.row->request_json), config_.limits);
    const int threads =
        config_.threads_per_job > 0 ? config_.threads_per_job : to_setup(c.spec).threads;
    c.cores = std::clamp(threads, 1, config_.cores);
  } catch (const std::exception& e) {
    // A stored request that no longer validates (e.g. limits lowered since it was accepted).
    c.invalid = problem(500, "/problems/invalid-stored-spec",
                        "The stored job spec is no longer valid", e.what());
  }
  return c;
}

bool JobManager::start_running(const std::string& id, const JobRow& row) {
  if (!store_.mark_running(id, now_rfc3339())) return false;
  {
    std::lock_guard lock(mutex_);
    live_[id].status = "running";
  }
  changed_cv_.notify_all();
  spdlog::info("job job_id={} transition=queued->running attempt={}", id, row.attempt);
  return true;
}

void JobManager::store_failure(const std::string& id, const json& problem) {
  store_.finish_failed(id, problem.dump(), now_rfc3339());
  metrics_.observe_run("failed", 0.0, 0.0);
}

void JobManager::store_stopped(const std::string& id, const JobRow& row) {
  bool by_user = false;
  {
    std::lock_guard lock(mutex_);
    by_user = live_[id].cancel_requested;
  }
  if (by_user || config_.shutdown != ShutdownPolicy::requeue) {
    store_.mark_cancelled(id, now_rfc3339());
    metrics_.observe_run("cancelled", 0.0, 0.0);
    spdlog::info("job job_id={} transition=running->cancelled", id);
  } else {
    store_.requeue(id, now_rfc3339());
    spdlog::info("job job_id={} transition=running->queued reason=shutdown attempt={}", id,
                 row.attempt + 1);
  }
}

void JobManager::store_success(const std::string& id, const JobOutput& out, Clock::time_point t0) {
  std::vector<std::pair<std::string, std::string>> sections;
  sections.emplace_back("parameters", out.parameters.dump());
  sections.emplace_back("parameter_units", out.parameter_units.dump());
  sections.emplace_back("curves", out.curves.dump());
  sections.emplace_back("curves_csv", out.curves_csv);
  if (!out.bands.is_null()) sections.emplace_back("bands", out.bands.dump());
  if (!out.fields.is_null()) sections.emplace_back("fields", out.fields.dump());
  if (!out.columns.is_null()) sections.emplace_back("columns", out.columns.dump());
  if (!out.fabric.is_null()) sections.emplace_back("fabric", out.fabric.dump());
  store_.finish_succeeded(id, summary_of(out.parameters).dump(), sections, now_rfc3339());
  const double wall = number_or(out.parameters, "wall_time_s",
                                std::chrono::duration<double>(Clock::now() - t0).count());
  metrics_.observe_run(
      "succeeded",
      number_or(out.parameters, "steps", 0.0) * number_or(out.parameters, "particle_count", 0.0),
      wall);
  spdlog::info("job job_id={} transition=running->succeeded wall_s={:.2f}", id, wall);
}

void JobManager::run_one(const std::string& id, const std::shared_ptr<std::atomic<bool>>& cancel,
                         std::uint64_t ticket) {
  // Every path takes its turn for cores, with 0 cores when it will not run, so that the tickets
  // behind it are served.
  const Claim claim = load_job(id, ticket);
  // Stopping: the job stays queued in the database.
  if (!acquire_cores(ticket, claim.cores)) return;
  struct Lease {
    JobManager& m;
    int n;
    ~Lease() {
      if (n > 0) m.release_cores(n);
    }
  } lease{*this, claim.cores};
  if (!claim.row || !start_running(id, *claim.row)) return;  // deleted or cancelled meanwhile
  const JobSpec& spec = claim.spec;
  const std::optional<json>& invalid = claim.invalid;
  const Clock::time_point t0 = Clock::now();

  if (invalid) {
    store_.finish_failed(id, invalid->dump(), now_rfc3339());
    spdlog::warn("job job_id={} transition=running->failed reason=invalid_stored_spec", id);
    return;
  }

  Clock::time_point last_write = t0 - std::chrono::hours(1);
  std::optional<Stage> last_written_stage;
  RunControl control;
  control.cancel = cancel.get();
  control.max_particle_steps = config_.limits.run_budget();
  std::optional<Stage> shown_stage;
  double shown_fraction = 0.0;
  RunEta eta_model(estimated_shear_steps(spec), expected_preparations(spec) * kPrepStepsTypical);
  control.on_progress = [&](const Progress& reported) {
    // Progress as users see it never goes back: the engine's consolidation fraction follows the
    // servo stress, which oscillates, so within a stage the largest fraction so far is shown.
    // The engine's shearing fraction (displacement / max) can pass 1 by the last step's advance;
    // the API promises 0..1.
    Progress p = reported;
    p.fraction = std::clamp(p.fraction, 0.0, 1.0);
    const std::string_view stage = stage_name(p.stage);
    if (p.stage == shown_stage) p.fraction = std::max(p.fraction, shown_fraction);
    shown_stage = p.stage;
    shown_fraction = p.fraction;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::optional<double> eta = eta_model.update(p.stage, p.fraction, p.step, elapsed);
    const double overall = eta_model.overall_fraction();
    double disp = 0.0;
    if (p.stage == Stage::shearing) disp = p.fraction * spec.test.max_displacement_mm;
    if (p.stage > Stage::shearing) disp = spec.test.max_displacement_mm;
    bool stage_changed = false;
    {
      std::lock_guard lock(mutex_);
      LiveJob& live = live_[id];
      stage_changed = live.stage != stage;
      live.stage = std::string(stage);
      live.fraction = p.fraction;
      live.displacement_mm = disp;
      live.overall_fraction = overall;
      live.eta_s = eta;
    }
    if (stage_changed) changed_cv_.notify_all();
    const Clock::time_point now = Clock::now();
    if (p.stage != last_written_stage ||
        now - last_write >= std::chrono::duration<double>(config_.progress_interval_s)) {
      try {
        store_.update_progress(id, p.stage, p.fraction, disp, eta, now_rfc3339());
      } catch (const std::exception& e) {
        // Progress rows are a convenience; a busy or full disk must not stop the run.
        spdlog::warn("job job_id={} progress_write_failed=\"{}\"", id, e.what());
      }
      last_write = now;
      last_written_stage = p.stage;
    }
  };

  std::optional<JobOutput> out;
  try {
    out = config_.runner(spec, control, config_.threads_per_job);
  } catch (const JobFailed& e) {
    store_failure(id, e.problem());
    spdlog::warn("job job_id={} transition=running->failed type={} detail=\"{}\"", id,
                 e.problem().value("type", ""), e.what());
    return;
  } catch (const std::exception& e) {
    store_failure(id, problem(500, "/problems/internal", "The run failed unexpectedly", e.what()));
    spdlog::error("job job_id={} transition=running->failed detail=\"{}\"", id, e.what());
    return;
  }
  if (!out) return store_stopped(id, *claim.row);
  store_success(id, *out, t0);
}

}  // namespace shearbox::server
