// The job store: the one interface that the job manager, the routes and the service use, with
// two implementations, each with its SQL in its own files: SQLite (sqlite_store.*, the default,
// an embedded file) and PostgreSQL (pg_store.*, many nodes on one database). open_store picks
// one from --db.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/run_control.hpp"

namespace shearbox::server {

// One row of the jobs table (migrations/001_jobs.sql), as a value.
struct JobRow {
  std::int64_t seq = 0;
  std::string id;
  std::string status;
  std::optional<std::string> preset;
  std::string label;
  std::string request_json;
  std::optional<std::string> idempotency_key;
  std::optional<std::string> body_hash;
  std::int64_t attempt = 1;
  std::optional<std::string> stage;
  std::optional<double> fraction, displacement_mm, eta_s;
  std::string created;
  std::optional<std::string> started, finished;
  std::string updated;
  std::optional<std::string> error_json, summary_json;
  std::optional<std::string> series_id;  // the series the job belongs to (migrations/004)
  // The lease (migrations/005): the node that holds or last held the job, the fencing token of
  // the last claim, and whether a cancellation waits for the running node to see it.
  std::optional<std::string> lease_node;
  std::int64_t lease_token = 0;
  bool cancel_requested = false;
};

// What a worker holds on a job it claimed: every write it makes about the job names both, and
// changes nothing once the lease was reaped and the job claimed again (a higher token).
struct JobLease {
  std::string node;
  std::int64_t token = 0;
};

// A renewal's answer: whether the lease is still this worker's, and whether a cancellation was
// asked for (on any node).
struct LeaseState {
  bool held = false;
  bool cancel_requested = false;
};

// One row of the series table (migrations/004_series.sql) with its status from the
// series_status view.
struct SeriesRow {
  std::int64_t seq = 0;
  std::string id;
  std::optional<std::string> preset;
  std::string label;
  std::string request_json;
  std::optional<std::string> idempotency_key;
  std::optional<std::string> body_hash;
  std::string created;
  std::optional<std::string> envelope_json;
  std::string status;  // read only: from the job statuses
};

// Filters of GET /v1/jobs and GET /v1/series; times are normalised RFC 3339 strings (time.hpp),
// compared as text.
struct HistoryQuery {
  std::optional<std::string> status, preset, label, created_after, created_before;
  std::optional<std::int64_t> before_seq;  // the cursor: rows with seq below this
  int limit = 50;
};

class Store {
 public:
  virtual ~Store() = default;

  // The database kind /v1/health names: "sqlite" or "postgresql".
  virtual const char* kind() const = 0;

  // --- writes (one transaction each)
  virtual void insert(const JobRow& row) = 0;

  // --- the queue: claims, leases, fenced writes (docs/SERVICE.md "Many nodes")
  // The oldest queued job that no live lease holds, leased to `node` for `lease_s` seconds of
  // the database's clock, in one statement (PostgreSQL: FOR UPDATE SKIP LOCKED, so claims on
  // many connections never wait for each other or take the same job). The row's lease_token is
  // the new fencing token. Nullopt when nothing is waiting.
  virtual std::optional<JobRow> claim(const std::string& node, double lease_s) = 0;
  // Extends the lease by `lease_s` from now while the job is queued or running.
  virtual LeaseState renew(const std::string& id, const JobLease& lease, double lease_s) = 0;
  // Claimed queued -> running; sets started on the first attempt. False if the lease is lost
  // or the job is no longer queued (cancelled meanwhile).
  virtual bool mark_running(const std::string& id, const JobLease& lease,
                            const std::string& now) = 0;
  virtual void update_progress(const std::string& id, const JobLease& lease, Stage stage,
                               double fraction, double displacement_mm, std::optional<double> eta_s,
                               const std::string& now) = 0;
  // running -> succeeded together with every result section, in one transaction; when the job
  // is the last of its series to succeed, the series' envelope is written in it too. False, with
  // nothing written, when the lease is lost.
  virtual bool finish_succeeded(const std::string& id, const JobLease& lease,
                                const std::string& summary_json,
                                const std::vector<std::pair<std::string, std::string>>& sections,
                                const std::string& now) = 0;
  virtual bool finish_failed(const std::string& id, const JobLease& lease,
                             const std::string& error_json, const std::string& now) = 0;
  // running -> cancelled by its worker (the engine stopped on a cancellation).
  virtual bool finish_cancelled(const std::string& id, const JobLease& lease,
                                const std::string& now) = 0;
  // Gives the job back: running -> queued with attempt + 1 (graceful shutdown with the requeue
  // policy), or cancelled if a cancellation was asked for meanwhile; a claimed job that had not
  // started is only freed.
  virtual bool release(const std::string& id, const JobLease& lease, const std::string& now) = 0;
  // A user's cancellation from any node: a queued job (claimed or not) is cancelled at once; a
  // running one gets cancel_requested, which its node's next renewal sees.
  enum class CancelRequest { cancelled, requested, finished, not_found };
  virtual CancelRequest request_cancel(const std::string& id, const std::string& now) = 0;
  // Every lease whose time has passed: running jobs go back to queued with attempt + 1 (or end
  // cancelled if a cancellation was asked for), claimed queued ones are freed. Returns how many
  // jobs it changed. Any node runs it.
  virtual int reap(const std::string& now) = 0;
  // Start-up of node `node`: its own leases from an earlier life are given back at once (as
  // reap, without waiting for them to expire), then reap. SQLite, one node per file, takes back
  // every lease. Returns how many running jobs went back to the queue.
  virtual int recover(const std::string& node, const std::string& now) = 0;
  // Calls `on_change(job_id)` whenever another node changes a job (PostgreSQL: LISTEN/NOTIFY on a
  // connection of its own); nothing for SQLite, whose only node sees its own changes. The
  // callback runs on the store's listener thread; a second call replaces the first, and
  // watch({}) stops it: once that returns, no callback runs (the job manager's shutdown).
  virtual void watch(std::function<void(const std::string& job_id)> on_change) { (void)on_change; }

  enum class DeleteResult { deleted, not_found, not_finished, in_series };
  // A job of a series is deleted with its series only (in_series).
  virtual DeleteResult remove(const std::string& id) = 0;

  // --- series
  // The series row and its jobs, in one transaction: all or none.
  virtual void insert_series(const SeriesRow& series, const std::vector<JobRow>& jobs) = 0;
  // The series with its jobs and results, once none of its jobs is queued or running.
  virtual DeleteResult remove_series(const std::string& id) = 0;
  virtual std::optional<SeriesRow> get_series(const std::string& id) = 0;
  virtual std::optional<SeriesRow> find_series_by_idempotency_key(const std::string& key) = 0;
  // The jobs of a series in insertion order (ascending normal stress).
  virtual std::vector<JobRow> series_jobs(const std::string& series_id) = 0;
  // Newest first, at most query.limit + 1 rows, as history().
  virtual std::vector<SeriesRow> series_history(const HistoryQuery& query) = 0;

  // --- reads
  virtual std::optional<JobRow> get(const std::string& id) = 0;
  virtual std::optional<JobRow> find_by_idempotency_key(const std::string& key) = 0;
  // Newest first, at most query.limit + 1 rows (the extra row tells that there is a next page).
  virtual std::vector<JobRow> history(const HistoryQuery& query) = 0;
  virtual std::optional<std::string> result(const std::string& id, const std::string& section) = 0;
  virtual std::map<std::string, std::int64_t> counts_by_status() = 0;
  // Jobs waiting, on every node (the admission limit, the queue depth): an index range count.
  virtual std::int64_t count_queued() = 0;
  virtual bool ping() = 0;

  // The schema version of the database (the migration check, tests, the start-up log).
  virtual std::int64_t schema_version() = 0;
};

struct StoreOptions {
  int connections = 4;         // SQLite: query_only readers beside the writer; PostgreSQL: the pool
  int busy_timeout_ms = 5000;  // SQLite only: how long a write waits for the file's lock
};

// A postgresql:// (or postgres://) URL opens the PostgreSQL store, anything else is a SQLite
// file path. Either is migrated before it is returned (throws SchemaTooNew for a newer one).
std::unique_ptr<Store> open_store(const std::string& db, const StoreOptions& options = {});

}  // namespace shearbox::server
