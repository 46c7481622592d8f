// The job store on PostgreSQL (libpq): a fixed pool of connections, each borrowed for one store
// function (one transaction); PostgreSQL's row locks order what SQLite's single writer ordered
// (a deletion checks and deletes under FOR UPDATE, the last job of a series writes the envelope
// under its series' row lock). Its SQL is in pg_store.cpp and pg_series_store.cpp; the
// migrations run under an advisory lock (pg_migrations.cpp).
//
// One node per database, as with SQLite's one server per file: start-up recovery takes every
// running job as interrupted, so a second node would re-run the first one's jobs. A store holds
// a session advisory lock (the node lock) on a connection of its own for its lifetime; a second
// store on the same database is refused (DatabaseInUse). A node that dies loses the lock with its
// connection. Many nodes on one database need the claims and leases of issue 28, phase 2.
#pragma once

#include <memory>
#include <stdexcept>

#include "server/connection_pool.hpp"
#include "server/postgres.hpp"
#include "server/store.hpp"

namespace shearbox::server {

// Another node holds the database's node lock.
class DatabaseInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PgStore final : public Store {
 public:
  // Connects `connections` times to the postgresql:// URL, takes the node lock, waiting up to
  // `node_lock_wait_ms` for it, and migrates (throws PgError when the server cannot be reached,
  // DatabaseInUse when another node holds the lock, SchemaTooNew for a newer schema).
  explicit PgStore(const std::string& url, int connections = 4, int node_lock_wait_ms = 10000);
  ~PgStore() override = default;
  PgStore(const PgStore&) = delete;
  PgStore& operator=(const PgStore&) = delete;

  const char* kind() const override { return "postgresql"; }

  void insert(const JobRow& row) override;
  bool mark_running(const std::string& id, const std::string& now) override;
  void update_progress(const std::string& id, Stage stage, double fraction, double displacement_mm,
                       std::optional<double> eta_s, const std::string& now) override;
  void finish_succeeded(const std::string& id, const std::string& summary_json,
                        const std::vector<std::pair<std::string, std::string>>& sections,
                        const std::string& now) override;
  void finish_failed(const std::string& id, const std::string& error_json,
                     const std::string& now) override;
  bool mark_cancelled(const std::string& id, const std::string& now) override;
  void requeue(const std::string& id, const std::string& now) override;
  std::pair<std::vector<std::string>, int> recover(const std::string& now) override;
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
  bool ping() override;
  std::int64_t schema_version() override;

 private:
  // A connection borrowed from the pool for the length of one store function; a connection that
  // broke is reset when it is borrowed.
  using Lease = ConnectionPool<PgConnection>::Lease;
  Lease lease();
  // In finish_succeeded's transaction, under the series' row lock (pg_series_store.cpp).
  static void store_envelope_if_complete(PgConnection& db, const std::string& series_id);

  std::unique_ptr<PgConnection> node_lock_;  // holds the node lock; no query runs on it
  ConnectionPool<PgConnection> pool_;
};

namespace detail {
// The INSERT of a new job, in the caller's transaction (a job alone, or a series' jobs).
void insert_pg_job(PgConnection& db, const JobRow& row);
// Every row of a jobs SELECT (select_jobs) as JobRows.
std::vector<JobRow> pg_job_rows(const PgResult& r);
}  // namespace detail

}  // namespace shearbox::server
