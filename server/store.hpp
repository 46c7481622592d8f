// Job storage on SQLite: one writer connection behind a mutex (every write is a short
// BEGIN IMMEDIATE transaction) and a small pool of query_only reader connections, so status and
// history reads never queue behind a write for long and never behind a simulation (workers
// only touch the database for progress rows and the final result transaction).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/run_control.hpp"
#include "server/sqlite.hpp"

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
  // Opens the file, applies the migrations (throws SchemaTooNew), opens `readers` readers.
  Store(const std::string& path, int readers = 4, int busy_timeout_ms = 5000);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // --- writes (writer connection, one transaction each)
  void insert(const JobRow& row);
  // queued -> running; sets started on the first attempt. False if the job is not queued.
  bool mark_running(const std::string& id, const std::string& now);
  void update_progress(const std::string& id, Stage stage, double fraction, double displacement_mm,
                       std::optional<double> eta_s, const std::string& now);
  // running -> succeeded together with every result section, in one transaction; when the job
  // is the last of its series to succeed, the series' envelope is written in it too.
  void finish_succeeded(const std::string& id, const std::string& summary_json,
                        const std::vector<std::pair<std::string, std::string>>& sections,
                        const std::string& now);
  void finish_failed(const std::string& id, const std::string& error_json, const std::string& now);
  // queued/running -> cancelled. False if the job had already finished (or does not exist).
  bool mark_cancelled(const std::string& id, const std::string& now);
  // running -> queued with attempt + 1 (graceful shutdown with the requeue policy).
  void requeue(const std::string& id, const std::string& now);
  // Start-up recovery: every job left running goes back to queued with attempt + 1. Returns the
  // ids of all queued jobs, oldest first, and how many were recovered from running.
  std::pair<std::vector<std::string>, int> recover(const std::string& now);
  enum class DeleteResult { deleted, not_found, not_finished, in_series };
  // A job of a series is deleted with its series only (in_series).
  DeleteResult remove(const std::string& id);

  // --- series (server/series_store.cpp)
  // The series row and its jobs, in one transaction: all or none.
  void insert_series(const SeriesRow& series, const std::vector<JobRow>& jobs);
  // The series with its jobs and results, once none of its jobs is queued or running.
  DeleteResult remove_series(const std::string& id);
  std::optional<SeriesRow> get_series(const std::string& id);
  std::optional<SeriesRow> find_series_by_idempotency_key(const std::string& key);
  // The jobs of a series in insertion order (ascending normal stress).
  std::vector<JobRow> series_jobs(const std::string& series_id);
  // Newest first, at most query.limit + 1 rows, as history().
  std::vector<SeriesRow> series_history(const HistoryQuery& query);

  // --- reads (reader pool)
  std::optional<JobRow> get(const std::string& id);
  std::optional<JobRow> find_by_idempotency_key(const std::string& key);
  // Newest first, at most query.limit + 1 rows (the extra row tells that there is a next page).
  std::vector<JobRow> history(const HistoryQuery& query);
  std::optional<std::string> result(const std::string& id, const std::string& section);
  std::map<std::string, std::int64_t> counts_by_status();
  bool ping();

  // For tests and the migration check: the schema version of the file.
  std::int64_t schema_version();

 private:
  class Lease;
  Lease lease();
  // In finish_succeeded's transaction: the envelope of the job's series once all its jobs have
  // succeeded (series_store.cpp).
  void store_envelope_if_complete(const std::string& job_id);

  std::mutex write_mutex_;
  std::unique_ptr<Connection> writer_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<Connection>> readers_;
  std::vector<Connection*> free_;
};

}  // namespace shearbox::server
