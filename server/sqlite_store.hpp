// The job store on SQLite: one writer connection behind a mutex (every write is a short
// BEGIN IMMEDIATE transaction) and a small pool of query_only reader connections, so status and
// history reads never queue behind a write for long and never behind a simulation (workers
// only touch the database for progress rows and the final result transaction). Its SQL is in
// sqlite_store.cpp and sqlite_series_store.cpp.
#pragma once

#include <memory>
#include <mutex>

#include "server/connection_pool.hpp"
#include "server/sqlite.hpp"
#include "server/store.hpp"

namespace shearbox::server {

class SqliteStore final : public Store {
 public:
  // Opens the file, applies the migrations (throws SchemaTooNew), opens `readers` readers.
  explicit SqliteStore(const std::string& path, int readers = 4, int busy_timeout_ms = 5000);
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  const char* kind() const override { return "sqlite"; }

  void insert(const JobRow& row) override;
  std::optional<JobRow> claim(const std::string& node, double lease_s) override;
  LeaseState renew(const std::string& id, const JobLease& lease, double lease_s) override;
  bool mark_running(const std::string& id, const JobLease& lease, const std::string& now) override;
  void update_progress(const std::string& id, const JobLease& lease, Stage stage, double fraction,
                       double displacement_mm, std::optional<double> eta_s,
                       const std::string& now) override;
  bool finish_succeeded(const std::string& id, const JobLease& lease,
                        const std::string& summary_json,
                        const std::vector<std::pair<std::string, std::string>>& sections,
                        const std::string& now) override;
  bool finish_failed(const std::string& id, const JobLease& lease, const std::string& error_json,
                     const std::string& now) override;
  bool finish_cancelled(const std::string& id, const JobLease& lease,
                        const std::string& now) override;
  bool release(const std::string& id, const JobLease& lease, const std::string& now) override;
  CancelRequest request_cancel(const std::string& id, const std::string& now) override;
  int reap(const std::string& now) override;
  int recover(const std::string& node, const std::string& now) override;
  DeleteResult remove(const std::string& id) override;

  void insert_series(const SeriesRow& series, const std::vector<JobRow>& jobs) override;
  DeleteResult remove_series(const std::string& id) override;
  std::optional<SeriesRow> get_series(const std::string& id) override;
  std::optional<SeriesRow> find_series_by_idempotency_key(const std::string& key) override;
  std::vector<JobRow> series_jobs(const std::string& series_id) override;
  std::vector<SeriesRow> series_history(const HistoryQuery& query) override;

  std::optional<JobRow> get(const std::string& id) override;
  std::optional<JobRow> find_by_idempotency_key(const std::string& key) override;
  std::vector<JobRow> history(const HistoryQuery& query) override;
  std::optional<std::string> result(const std::string& id, const std::string& section) override;
  std::map<std::string, std::int64_t> counts_by_status() override;
  std::int64_t count_queued() override;
  bool ping() override;
  std::int64_t schema_version() override;

 private:
  // A reader connection borrowed from the pool for the length of one query function.
  using Lease = ConnectionPool<Connection>::Lease;
  Lease lease() { return readers_.lease(); }
  // In finish_succeeded's transaction: the envelope of the job's series once all its jobs have
  // succeeded (sqlite_series_store.cpp).
  void store_envelope_if_complete(const std::string& job_id);

  std::mutex write_mutex_;
  std::unique_ptr<Connection> writer_;
  ConnectionPool<Connection> readers_;
};

namespace detail {
// The INSERT of a new job, in the caller's transaction (a job alone, or a series' jobs).
void insert_sqlite_job(Connection& db, const JobRow& row);
}  // namespace detail

}  // namespace shearbox::server
