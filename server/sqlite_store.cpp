#include "server/sqlite_store.hpp"

#include <algorithm>

#include "server/migrations.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::insert_sqlite_job;
using detail::read_job_row;
using detail::select_jobs;

SqliteStore::SqliteStore(const std::string& path, int readers, int busy_timeout_ms) {
  writer_ = std::make_unique<Connection>(path, false, busy_timeout_ms);
  migrate(*writer_);
  for (int k = 0; k < std::max(1, readers); ++k)
    readers_.add(std::make_unique<Connection>(path, true, busy_timeout_ms));
}

SqliteStore::~SqliteStore() {
  std::lock_guard lock(write_mutex_);
  // Fold the WAL back into the database file so a clean shutdown leaves one file.
  try {
    writer_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const SqliteError&) {
    // A reader still holding a snapshot only delays the checkpoint; nothing is lost.
  }
}

void SqliteStore::insert(const JobRow& r) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  insert_sqlite_job(*writer_, r);
  tx.commit();
}

void detail::insert_sqlite_job(Connection& db, const JobRow& r) {
  db.prepare(
        "INSERT INTO jobs (id, status, preset, label, request_json, idempotency_key, "
        "body_hash, attempt, created, updated, series_id) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
        "?8, ?9, ?10, ?11)")
      .bind(1, r.id)
      .bind(2, r.status)
      .bind(3, r.preset)
      .bind(4, r.label)
      .bind(5, r.request_json)
      .bind(6, r.idempotency_key)
      .bind(7, r.body_hash)
      .bind(8, r.attempt)
      .bind(9, r.created)
      .bind(10, r.updated)
      .bind(11, r.series_id)
      .run();
}

Store::DeleteResult SqliteStore::remove(const std::string& id) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  std::optional<std::string> status, series;
  {
    Statement s = writer_->prepare("SELECT status, series_id FROM jobs WHERE id = ?1");
    s.bind(1, id);
    if (s.step()) {
      status = s.text(0);
      series = s.text_or_null(1);
    }
  }
  if (!status) return DeleteResult::not_found;
  if (series) return DeleteResult::in_series;
  if (*status == "queued" || *status == "running") return DeleteResult::not_finished;
  writer_->prepare("DELETE FROM results WHERE job_id = ?1").bind(1, id).run();
  writer_->prepare("DELETE FROM jobs WHERE id = ?1").bind(1, id).run();
  tx.commit();
  return DeleteResult::deleted;
}

std::optional<JobRow> SqliteStore::get(const std::string& id) {
  Lease c = lease();
  Statement s = c->prepare(select_jobs("WHERE id = ?1"));
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_job_row(s);
}

std::optional<JobRow> SqliteStore::find_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  Statement s = c->prepare(select_jobs("WHERE idempotency_key = ?1"));
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return read_job_row(s);
}

std::vector<JobRow> SqliteStore::history(const HistoryQuery& q) {
  // One constant statement: a NULL parameter switches its filter off.
  Lease c = lease();
  Statement s =
      c->prepare(select_jobs("WHERE (?1 IS NULL OR status = ?1) AND (?2 IS NULL OR preset = ?2) "
                             "AND (?3 IS NULL OR label = ?3) AND (?4 IS NULL OR created > ?4) "
                             "AND (?5 IS NULL OR created < ?5) AND (?6 IS NULL OR seq < ?6) "
                             "ORDER BY seq DESC LIMIT ?7"));
  s.bind(1, q.status)
      .bind(2, q.preset)
      .bind(3, q.label)
      .bind(4, q.created_after)
      .bind(5, q.created_before)
      .bind(6, q.before_seq)
      .bind(7, static_cast<std::int64_t>(q.limit) + 1);
  std::vector<JobRow> rows;
  while (s.step()) rows.push_back(read_job_row(s));
  return rows;
}

std::optional<std::string> SqliteStore::result(const std::string& id, const std::string& section) {
  Lease c = lease();
  Statement s = c->prepare("SELECT content FROM results WHERE job_id = ?1 AND section = ?2");
  s.bind(1, id).bind(2, section);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::map<std::string, std::int64_t> SqliteStore::counts_by_status() {
  Lease c = lease();
  Statement s = c->prepare("SELECT status, count(*) FROM jobs GROUP BY status");
  std::map<std::string, std::int64_t> out;
  while (s.step()) out[s.text(0)] = s.integer(1);
  return out;
}

std::int64_t SqliteStore::count_queued() {
  Lease c = lease();
  Statement s = c->prepare("SELECT count(*) FROM jobs WHERE status = 'queued'");
  s.step();
  return s.integer(0);
}

bool SqliteStore::ping() {
  try {
    Lease c = lease();
    Statement s = c->prepare("SELECT count(*) FROM jobs WHERE seq < 0");
    return s.step();
  } catch (const SqliteError&) {
    return false;
  }
}

std::int64_t SqliteStore::schema_version() {
  std::lock_guard lock(write_mutex_);
  return writer_->user_version();
}

}  // namespace shearbox::server
