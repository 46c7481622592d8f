// The worker side of JobManager (job_manager.hpp): a worker's loop (take a turn, claim, wait for
// cores, run, write the end fenced by the lease), the renewer's loop (renew, pass cancellations
// on, reap), and the core budget. job_manager.cpp has what the HTTP handlers call.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <thread>

#include "api/parameter_list.hpp"
#include "api/problem.hpp"
#include "server/job_manager.hpp"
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

void JobManager::work() {
  for (;;) {
    std::uint64_t ticket = 0;
    {
      std::lock_guard lock(mutex_);
      ticket = next_ticket_++;
    }
    const std::optional<Claimed> claimed = claim_in_turn(ticket);
    if (!claimed) break;
    const std::string& id = claimed->row.id;
    try {
      run_one(claimed->row, *claimed->held, ticket);
      cancel_rest_of_series(id);
    } catch (const std::exception& e) {
      // Only the database can throw here (a disk error, a lost server); the job stays as the
      // database has it, and its lease expires if it was running.
      spdlog::error("job job_id={} worker_error=\"{}\"", id, e.what());
      pass_turn(ticket);
    }
    {
      std::lock_guard lock(mutex_);
      if (const auto it = held_.find(id); it != held_.end() && it->second == claimed->held)
        held_.erase(it);  // only this worker's own claim
    }
    changed(id);
  }
  --alive_;
}

void JobManager::pass_turn(std::uint64_t ticket) {
  {
    std::lock_guard lock(mutex_);
    if (serving_ticket_ != ticket) return;
    ++serving_ticket_;
  }
  cores_cv_.notify_all();
}

std::optional<JobManager::Claimed> JobManager::claim_in_turn(std::uint64_t ticket) {
  {
    std::unique_lock lock(mutex_);
    cores_cv_.wait(lock, [&] { return stopping_ || serving_ticket_ == ticket; });
  }
  const auto poll = std::chrono::duration<double>(config_.idle_poll_s);
  for (;;) {
    std::uint64_t generation = 0;
    {
      // Not while every core is taken: the claimed job would wait here, leased, while an idle
      // node could run it.
      std::unique_lock lock(mutex_);
      cores_cv_.wait(lock, [&] { return stopping_ || free_cores_ > 0; });
      generation = generation_;
      if (stopping_) break;
    }
    std::optional<JobRow> row;
    try {
      row = store_.claim(config_.node, config_.lease_s);
    } catch (const std::exception& e) {
      spdlog::warn("claim_failed=\"{}\"", e.what());  // the database is away: try again later
    }
    if (row) {
      auto held = std::make_shared<Held>();
      held->live.status = "queued";
      held->lease = {config_.node, row->lease_token};
      std::lock_guard lock(mutex_);
      HeldPtr& slot = held_[row->id];
      if (slot) {  // an earlier claim of ours whose lease was reaped: it writes nothing more
        slot->lost = true;
        slot->cancel = true;
      }
      slot = held;
      return Claimed{std::move(*row), held};
    }
    std::unique_lock lock(mutex_);
    work_cv_.wait_for(lock, poll, [&] { return stopping_ || generation_ != generation; });
  }
  pass_turn(ticket);
  return std::nullopt;
}

void JobManager::renew_loop() {
  const auto period = std::chrono::duration<double>(config_.lease_s / 3.0);
  std::unique_lock lock(mutex_);
  while (!renewer_stopping_) {
    renew_cv_.wait_for(lock, period, [&] { return renewer_stopping_ || renew_now_; });
    if (renewer_stopping_) break;
    renew_now_ = false;
    lock.unlock();
    renew_all();
    lock.lock();
  }
}

void JobManager::renew_all() {
  std::vector<std::pair<std::string, HeldPtr>> held;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, h] : held_)
      if (!h->lost) held.emplace_back(id, h);
  }
  for (const auto& [id, h] : held) {
    LeaseState state;
    try {
      state = store_.renew(id, h->lease, config_.lease_s);
    } catch (const std::exception& e) {
      spdlog::warn("job job_id={} lease_renewal_failed=\"{}\"", id, e.what());
      continue;  // the database is away: the lease may yet hold, and writes are fenced anyway
    }
    std::lock_guard lock(mutex_);
    if (!state.held) {
      h->lost = true;
      h->cancel = true;
    } else if (state.cancel_requested) {
      // Only a running row carries the flag, so the job runs here, or is about to: between its
      // `running` write and the engine's start it is still shown queued in memory.
      stop_for_user(*h);
    }
  }
  cores_cv_.notify_all();  // a job waiting for cores may have been cancelled
  try {
    if (const int n = store_.reap(now_rfc3339()); n > 0) {
      spdlog::info("reaped_expired_leases={}", n);
      changed("");
    }
  } catch (const std::exception& e) {
    spdlog::warn("reap_failed=\"{}\"", e.what());
  }
}

void JobManager::stop_for_user(Held& held) {
  held.live.cancel_requested = true;
  held.cancel = true;
}

bool JobManager::acquire_cores(std::uint64_t ticket, int cores, const std::atomic<bool>& cancel) {
  std::unique_lock lock(mutex_);
  cores_cv_.wait(lock, [&] { return stopping_ || cancel.load() || free_cores_ >= cores; });
  const bool ok = !stopping_ && !cancel.load();
  if (ok) free_cores_ -= cores;
  lock.unlock();
  pass_turn(ticket);
  return ok;
}

void JobManager::release_cores(int cores) {
  {
    std::lock_guard lock(mutex_);
    free_cores_ += cores;
  }
  cores_cv_.notify_all();
}

JobManager::Claim JobManager::load_job(const JobRow& row) const {
  Claim c;
  try {
    c.spec = parse_stored_job_spec(json::parse(row.request_json), config_.limits);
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

bool JobManager::start_running(const JobRow& row, Held& held) {
  if (!store_.mark_running(row.id, held.lease, now_rfc3339())) return false;
  {
    std::lock_guard lock(mutex_);
    held.live.status = "running";
  }
  changed(row.id);
  spdlog::info("job job_id={} transition=queued->running attempt={} node={}", row.id, row.attempt,
               config_.node);
  return true;
}

void JobManager::store_failure(const std::string& id, const JobLease& lease, const json& problem) {
  if (!store_.finish_failed(id, lease, problem.dump(), now_rfc3339()))
    return spdlog::warn("job job_id={} lease_lost=true result_dropped=failed", id);
  metrics_.observe_run("failed", 0.0, 0.0);
}

void JobManager::store_stopped(const std::string& id, Held& held, std::int64_t attempt) {
  bool by_user = false, lost = false;
  {
    std::lock_guard lock(mutex_);
    by_user = held.live.cancel_requested;
    lost = held.lost;
  }
  const JobLease& lease = held.lease;
  if (lost) {
    // Another node re-queued the job when this lease expired (a stall, a partition) and may run
    // it already: nothing of this run is written.
    spdlog::warn("job job_id={} lease_lost=true transition=none", id);
  } else if (by_user || config_.shutdown != ShutdownPolicy::requeue) {
    store_.finish_cancelled(id, lease, now_rfc3339());
    metrics_.observe_run("cancelled", 0.0, 0.0);
    spdlog::info("job job_id={} transition=running->cancelled", id);
  } else if (store_.release(id, lease, now_rfc3339())) {
    // A cancellation asked on another node and not yet seen here ends it cancelled instead.
    const std::optional<JobRow> now = store_.get(id);
    spdlog::info("job job_id={} transition=running->{} reason=shutdown attempt={}", id,
                 now ? now->status : "-", now ? now->attempt : attempt + 1);
  }
}

void JobManager::store_success(const std::string& id, const JobLease& lease, const JobOutput& out,
                               Clock::time_point t0) {
  std::vector<std::pair<std::string, std::string>> sections;
  sections.emplace_back("parameters", out.parameters.dump());
  sections.emplace_back("parameter_units", out.parameter_units.dump());
  sections.emplace_back("curves", out.curves.dump());
  sections.emplace_back("curves_csv", out.curves_csv);
  if (!out.bands.is_null()) sections.emplace_back("bands", out.bands.dump());
  if (!out.fields.is_null()) sections.emplace_back("fields", out.fields.dump());
  if (!out.columns.is_null()) sections.emplace_back("columns", out.columns.dump());
  if (!out.fabric.is_null()) sections.emplace_back("fabric", out.fabric.dump());
  if (!store_.finish_succeeded(id, lease, summary_of(out.parameters).dump(), sections,
                               now_rfc3339()))
    return spdlog::warn("job job_id={} lease_lost=true result_dropped=succeeded", id);
  const double wall = number_or(out.parameters, "wall_time_s",
                                std::chrono::duration<double>(Clock::now() - t0).count());
  metrics_.observe_run(
      "succeeded",
      number_or(out.parameters, "steps", 0.0) * number_or(out.parameters, "particle_count", 0.0),
      wall);
  spdlog::info("job job_id={} transition=running->succeeded wall_s={:.2f} node={}", id, wall,
               config_.node);
}

void JobManager::run_one(const JobRow& row, Held& held, std::uint64_t ticket) {
  const std::string& id = row.id;
  const Claim claim = load_job(row);
  const JobLease lease = held.lease;  // set at the claim, never changed
  if (!acquire_cores(ticket, claim.cores, held.cancel)) {
    bool lost = false, stopping = false;
    {
      std::lock_guard lock(mutex_);
      lost = held.lost;
      stopping = stopping_;
    }
    // Stopping: the claimed job goes back to the queue untouched. Otherwise it was cancelled
    // (the database has it so already) or its lease was lost.
    if (stopping && !lost) store_.release(id, lease, now_rfc3339());
    return;
  }
  struct CoreLease {
    JobManager& m;
    int n;
    ~CoreLease() {
      if (n > 0) m.release_cores(n);
    }
  } cores{*this, claim.cores};
  if (!start_running(row, held)) return;  // cancelled meanwhile, or the lease lost
  const JobSpec& spec = claim.spec;
  const Clock::time_point t0 = Clock::now();

  if (claim.invalid) {
    store_.finish_failed(id, lease, claim.invalid->dump(), now_rfc3339());
    spdlog::warn("job job_id={} transition=running->failed reason=invalid_stored_spec", id);
    return;
  }

  Clock::time_point last_write = t0 - std::chrono::hours(1);
  std::optional<Stage> last_written_stage;
  RunControl control;
  control.cancel = &held.cancel;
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
      LiveJob& live = held.live;
      stage_changed = live.stage != stage;
      live.stage = std::string(stage);
      live.fraction = p.fraction;
      live.displacement_mm = disp;
      live.overall_fraction = overall;
      live.eta_s = eta;
    }
    if (stage_changed) changed(id);
    const Clock::time_point now = Clock::now();
    if (p.stage != last_written_stage ||
        now - last_write >= std::chrono::duration<double>(config_.progress_interval_s)) {
      try {
        store_.update_progress(id, lease, p.stage, p.fraction, disp, eta, now_rfc3339());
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
    store_failure(id, lease, e.problem());
    spdlog::warn("job job_id={} transition=running->failed type={} detail=\"{}\"", id,
                 e.problem().value("type", ""), e.what());
    return;
  } catch (const std::exception& e) {
    store_failure(id, lease,
                  problem(500, "/problems/internal", "The run failed unexpectedly", e.what()));
    spdlog::error("job job_id={} transition=running->failed detail=\"{}\"", id, e.what());
    return;
  }
  if (!out) return store_stopped(id, held, row.attempt);
  store_success(id, lease, *out, t0);
}

}  // namespace shearbox::server
