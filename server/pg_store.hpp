// The job store on PostgreSQL (libpq): a fixed pool of connections, each borrowed for one store
// function (one transaction); PostgreSQL's row locks order what SQLite's single writer ordered
// (a deletion checks and deletes under FOR UPDATE, the last job of a series writes the envelope
// under its series' row lock). Its SQL is in pg_store.cpp and pg_series_store.cpp; the
// migrations run under an advisory lock (pg_migrations.cpp).
//
// Many nodes on one database (docs/SERVICE.md "Many nodes"): the jobs table is the queue,
// claimed FOR UPDATE SKIP LOCKED, leased, fenced (pg_queue_store.cpp); changes are announced on
// the channel shearbox_jobs, which watch() listens to on a connection of its own.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

#include "server/connection_pool.hpp"
#include "server/postgres.hpp"
#include "server/store.hpp"

namespace shearbox::server {

class PgStore final : public Store {
 public:
  // Connects `connections` times to the postgresql:// URL and migrates (throws PgError when the
  // server cannot be reached, SchemaTooNew for a newer schema).
  explicit PgStore(const std::string& url, int connections = 4);
  ~PgStore() override;
  PgStore(const PgStore&) = delete;
  PgStore& operator=(const PgStore&) = delete;

  const char* kind() const override { return "postgresql"; }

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
  void watch(std::function<void(const std::string& job_id)> on_change) override;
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
  // A connection borrowed from the pool for the length of one store function; a connection that
  // broke is reset when it is borrowed.
  using Lease = ConnectionPool<PgConnection>::Lease;
  Lease lease();
  // In finish_succeeded's transaction, under the series' row lock (pg_series_store.cpp).
  static void store_envelope_if_complete(PgConnection& db, const std::string& series_id);

  // The listener thread's loop: LISTEN shearbox_jobs, each announcement to on_change.
  void listen(const std::function<void(const std::string&)>& on_change);

  std::string url_;
  ConnectionPool<PgConnection> pool_;
  std::atomic<bool> stop_listening_{false};
  std::thread listener_;
};

namespace detail {
// The INSERT of a new job, in the caller's transaction (a job alone, or a series' jobs).
void insert_pg_job(PgConnection& db, const JobRow& row);
// Every row of a jobs SELECT (select_jobs) as JobRows.
std::vector<JobRow> pg_job_rows(const PgResult& r);
}  // namespace detail

}  // namespace shearbox::server
