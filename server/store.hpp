// The job store: the one interface that the job manager, the routes and the service use, with
// two implementations, each with its SQL in its own files: SQLite (sqlite_store.*, the default,
// an embedded file) and PostgreSQL (pg_store.*, many nodes on one database). open_store picks
// one from --db.
#pragma once

#include <cstdint>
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
  // queued -> running; sets started on the first attempt. False if the job is not queued.
  virtual bool mark_running(const std::string& id, const std::string& now) = 0;
  virtual void update_progress(const std::string& id, Stage stage, double fraction,
                               double displacement_mm, std::optional<double> eta_s,
                               const std::string& now) = 0;
  // running -> succeeded together with every result section, in one transaction; when the job
  // is the last of its series to succeed, the series' envelope is written in it too.
  virtual void finish_succeeded(const std::string& id, const std::string& summary_json,
                                const std::vector<std::pair<std::string, std::string>>& sections,
                                const std::string& now) = 0;
  virtual void finish_failed(const std::string& id, const std::string& error_json,
                             const std::string& now) = 0;
  // queued/running -> cancelled. False if the job had already finished (or does not exist).
  virtual bool mark_cancelled(const std::string& id, const std::string& now) = 0;
  // running -> queued with attempt + 1 (graceful shutdown with the requeue policy).
  virtual void requeue(const std::string& id, const std::string& now) = 0;
  // Start-up recovery: every job left running goes back to queued with attempt + 1. Returns the
  // ids of all queued jobs, oldest first, and how many were recovered from running.
  virtual std::pair<std::vector<std::string>, int> recover(const std::string& now) = 0;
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
  virtual bool ping() = 0;

  // The schema version of the database (the migration check, tests, the start-up log).
  virtual std::int64_t schema_version() = 0;
};

struct StoreOptions {
  int connections = 4;         // SQLite: query_only readers beside the writer; PostgreSQL: the pool
  int busy_timeout_ms = 5000;  // SQLite only: how long a write waits for the file's lock
  // PostgreSQL only: how long a start waits for the node lock of a node that just died (its
  // server notices the closed connection within moments) before refusing with DatabaseInUse.
  int node_lock_wait_ms = 10000;
};

// A postgresql:// (or postgres://) URL opens the PostgreSQL store, anything else is a SQLite
// file path. Either is migrated before it is returned (throws SchemaTooNew for a newer one).
std::unique_ptr<Store> open_store(const std::string& db, const StoreOptions& options = {});

}  // namespace shearbox::server
