#include "server/pg_store.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "server/migrations.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::insert_pg_job;
using detail::pg_job_rows;
using detail::select_jobs;

namespace {

// The node lock's key: "shearbox" in ASCII as the migration lock's, with its last bit set.
constexpr const char* kNodeLockKey = "8316008181144907641";

// Takes the session advisory lock of a node on `c`, trying every 100 ms for `wait_ms`.
void take_node_lock(PgConnection& c, int wait_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  for (;;) {
    const PgResult r = c.run("SELECT pg_try_advisory_lock($1::bigint)", std::string(kNodeLockKey));
    if (r.text(0, 0) == "t") return;
    if (std::chrono::steady_clock::now() >= deadline)
      throw DatabaseInUse(
          "another shearbox serve uses this PostgreSQL database (waited " +
          std::to_string(wait_ms) +
          " ms for its node lock); one node per database for now (docs/SERVICE.md, \"Storage\")");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

PgStore::PgStore(const std::string& url, int connections, int node_lock_wait_ms) {
  node_lock_ = std::make_unique<PgConnection>(url);
  take_node_lock(*node_lock_, node_lock_wait_ms);
  for (int k = 0; k < std::max(1, connections); ++k) pool_.add(std::make_unique<PgConnection>(url));
  migrate(pool_.first());
}

PgStore::Lease PgStore::lease() {
  Lease c = pool_.lease();
  c->ensure_ok();  // never throws; if it stays broken, the query throws PgError naming why
  return c;
}

std::vector<JobRow> detail::pg_job_rows(const PgResult& r) {
  std::vector<JobRow> rows;
  for (int i = 0; i < r.rows(); ++i) rows.push_back(read_job_row(PgRow(r, i)));
  return rows;
}

void PgStore::insert(const JobRow& r) {
  Lease c = lease();
  insert_pg_job(*c, r);  // one statement: its own transaction
}

void detail::insert_pg_job(PgConnection& db, const JobRow& r) {
  db.run(
      "INSERT INTO jobs (id, status, preset, label, request_json, idempotency_key, body_hash, "
      "attempt, created, updated, series_id) VALUES ($1, $2, $3, $4, $5, $6, $7, $8::bigint, $9, "
      "$10, $11)",
      r.id, r.status, r.preset, r.label, r.request_json, r.idempotency_key, r.body_hash, r.attempt,
      r.created, r.updated, r.series_id);
}

bool PgStore::mark_running(const std::string& id, const std::string& now) {
  Lease c = lease();
  return c->run(
              "UPDATE jobs SET status = 'running', started = coalesce(started, $2), "
              "updated = $2, stage = NULL, fraction = NULL, displacement_mm = NULL, "
              "eta_s = NULL WHERE id = $1 AND status = 'queued'",
              id, now)
             .affected() == 1;
}

void PgStore::update_progress(const std::string& id, Stage stage, double fraction,
                              double displacement_mm, std::optional<double> eta_s,
                              const std::string& now) {
  Lease c = lease();
  c->run(
      "UPDATE jobs SET stage = $2, fraction = $3::float8, displacement_mm = $4::float8, "
      "eta_s = $5::float8, updated = $6 WHERE id = $1 AND status = 'running'",
      id, std::string(stage_name(stage)), fraction, displacement_mm, eta_s, now);
}

void PgStore::finish_succeeded(const std::string& id, const std::string& summary_json,
                               const std::vector<std::pair<std::string, std::string>>& sections,
                               const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // The series' row first: the last two jobs of a series finishing on two connections take
  // turns here, so the second sees the first's success and writes the envelope.
  const PgResult series = c->run(
      "SELECT s.id FROM series s JOIN jobs j ON j.series_id = s.id WHERE j.id = $1 "
      "FOR UPDATE OF s",
      id);
  c->run("DELETE FROM results WHERE job_id = $1", id);
  for (const auto& [section, content] : sections)
    c->run("INSERT INTO results (job_id, section, content) VALUES ($1, $2, $3)", id, section,
           content);
  c->run(
      "UPDATE jobs SET status = 'succeeded', finished = $2, updated = $2, summary_json = $3, "
      "stage = $4, fraction = 1.0, eta_s = 0.0, error_json = NULL WHERE id = $1",
      id, now, summary_json, std::string(stage_name(Stage::analysing)));
  if (series.rows() == 1) store_envelope_if_complete(*c, series.text(0, 0));
  tx.commit();
}

void PgStore::finish_failed(const std::string& id, const std::string& error_json,
                            const std::string& now) {
  Lease c = lease();
  c->run(
      "UPDATE jobs SET status = 'failed', finished = $2, updated = $2, error_json = $3, "
      "eta_s = NULL WHERE id = $1",
      id, now, error_json);
}

bool PgStore::mark_cancelled(const std::string& id, const std::string& now) {
  Lease c = lease();
  return c->run(
              "UPDATE jobs SET status = 'cancelled', finished = $2, updated = $2, "
              "eta_s = NULL WHERE id = $1 AND status IN ('queued', 'running')",
              id, now)
             .affected() == 1;
}

void PgStore::requeue(const std::string& id, const std::string& now) {
  Lease c = lease();
  c->run(
      "UPDATE jobs SET status = 'queued', attempt = attempt + 1, updated = $2, stage = NULL, "
      "fraction = NULL, displacement_mm = NULL, eta_s = NULL "
      "WHERE id = $1 AND status = 'running'",
      id, now);
}

std::pair<std::vector<std::string>, int> PgStore::recover(const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  const int recovered = static_cast<int>(
      c->run("UPDATE jobs SET status = 'queued', attempt = attempt + 1, updated = $1, "
             "stage = NULL, fraction = NULL, displacement_mm = NULL, eta_s = NULL "
             "WHERE status = 'running'",
             now)
          .affected());
  const PgResult r = c->query("SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq");
  std::vector<std::string> ids;
  for (int i = 0; i < r.rows(); ++i) ids.push_back(r.text(i, 0));
  tx.commit();
  return {ids, recovered};
}

Store::DeleteResult PgStore::remove(const std::string& id) {
  Lease c = lease();
  PgTransaction tx(*c);
  // FOR UPDATE: a worker cannot start the job between this check and the DELETE.
  const PgResult r = c->run("SELECT status, series_id FROM jobs WHERE id = $1 FOR UPDATE", id);
  if (r.rows() == 0) return DeleteResult::not_found;
  if (!r.is_null(0, 1)) return DeleteResult::in_series;
  const std::string status = r.text(0, 0);
  if (status == "queued" || status == "running") return DeleteResult::not_finished;
  c->run("DELETE FROM results WHERE job_id = $1", id);
  c->run("DELETE FROM jobs WHERE id = $1", id);
  tx.commit();
  return DeleteResult::deleted;
}

std::optional<JobRow> PgStore::get(const std::string& id) {
  Lease c = lease();
  std::vector<JobRow> rows = pg_job_rows(c->run(select_jobs("WHERE id = $1").c_str(), id));
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::optional<JobRow> PgStore::find_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  std::vector<JobRow> rows =
      pg_job_rows(c->run(select_jobs("WHERE idempotency_key = $1").c_str(), key));
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::vector<JobRow> PgStore::history(const HistoryQuery& q) {
  // One constant statement: a NULL parameter switches its filter off.
  static const std::string sql = select_jobs(
      "WHERE ($1::text IS NULL OR status = $1) AND ($2::text IS NULL OR preset = $2) "
      "AND ($3::text IS NULL OR label = $3) AND ($4::text IS NULL OR created > $4) "
      "AND ($5::text IS NULL OR created < $5) AND ($6::bigint IS NULL OR seq < $6) "
      "ORDER BY seq DESC LIMIT $7::bigint");
  Lease c = lease();
  return pg_job_rows(c->run(sql.c_str(), q.status, q.preset, q.label, q.created_after,
                            q.created_before, q.before_seq,
                            static_cast<std::int64_t>(q.limit) + 1));
}

std::optional<std::string> PgStore::result(const std::string& id, const std::string& section) {
  Lease c = lease();
  const PgResult r =
      c->run("SELECT content FROM results WHERE job_id = $1 AND section = $2", id, section);
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::map<std::string, std::int64_t> PgStore::counts_by_status() {
  Lease c = lease();
  const PgResult r = c->query("SELECT status, count(*) FROM jobs GROUP BY status");
  std::map<std::string, std::int64_t> out;
  for (int i = 0; i < r.rows(); ++i) out[r.text(i, 0)] = PgRow(r, i).integer(1);
  return out;
}

bool PgStore::ping() {
  try {
    Lease c = lease();
    return c->query("SELECT count(*) FROM jobs WHERE seq < 0").rows() == 1;
  } catch (const PgError&) {
    return false;
  }
}

std::int64_t PgStore::schema_version() {
  Lease c = lease();
  const PgResult r = c->query("SELECT version FROM schema_version");
  return PgRow(r, 0).integer(0);
}

}  // namespace shearbox::server
