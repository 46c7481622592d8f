// The SQLite store's series functions (store.hpp, "series"): the series table of
// migrations/004_series.sql, its status view, and the envelope written with the last job.
#include "server/sqlite_store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::kSeriesSelect;
using detail::read_series_row;

void SqliteStore::insert_series(const SeriesRow& r, const std::vector<JobRow>& jobs) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  writer_
      ->prepare(
          "INSERT INTO series (id, preset, label, request_json, idempotency_key, body_hash, "
          "created) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)")
      .bind(1, r.id)
      .bind(2, r.preset)
      .bind(3, r.label)
      .bind(4, r.request_json)
      .bind(5, r.idempotency_key)
      .bind(6, r.body_hash)
      .bind(7, r.created)
      .run();
  for (const JobRow& j : jobs) detail::insert_sqlite_job(*writer_, j);
  tx.commit();
}

Store::DeleteResult SqliteStore::remove_series(const std::string& id) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  {
    Statement s = writer_->prepare("SELECT count(*) FROM series WHERE id = ?1");
    s.bind(1, id);
    if (!s.step() || s.integer(0) == 0) return DeleteResult::not_found;
  }
  {
    Statement s = writer_->prepare(
        "SELECT count(*) FROM jobs WHERE series_id = ?1 AND status IN ('queued', 'running')");
    s.bind(1, id);
    if (s.step() && s.integer(0) > 0) return DeleteResult::not_finished;
  }
  writer_->prepare("DELETE FROM results WHERE job_id IN (SELECT id FROM jobs WHERE series_id = ?1)")
      .bind(1, id)
      .run();
  writer_->prepare("DELETE FROM jobs WHERE series_id = ?1").bind(1, id).run();
  writer_->prepare("DELETE FROM series WHERE id = ?1").bind(1, id).run();
  tx.commit();
  return DeleteResult::deleted;
}

std::optional<SeriesRow> SqliteStore::get_series(const std::string& id) {
  Lease c = lease();
  Statement s = c->prepare(std::string(kSeriesSelect) + "WHERE s.id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_series_row(s);
}

std::optional<SeriesRow> SqliteStore::find_series_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  Statement s = c->prepare(std::string(kSeriesSelect) + "WHERE s.idempotency_key = ?1");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return read_series_row(s);
}

std::vector<JobRow> SqliteStore::series_jobs(const std::string& series_id) {
  Lease c = lease();
  Statement s = c->prepare(detail::select_jobs("WHERE series_id = ?1 ORDER BY seq"));
  s.bind(1, series_id);
  std::vector<JobRow> rows;
  while (s.step()) rows.push_back(detail::read_job_row(s));
  return rows;
}

std::vector<SeriesRow> SqliteStore::series_history(const HistoryQuery& q) {
  Lease c = lease();
  Statement s = c->prepare(std::string(kSeriesSelect) +
                           "WHERE (?1 IS NULL OR v.status = ?1) AND (?2 IS NULL OR s.preset = ?2) "
                           "AND (?3 IS NULL OR s.label = ?3) AND (?4 IS NULL OR s.created > ?4) "
                           "AND (?5 IS NULL OR s.created < ?5) AND (?6 IS NULL OR s.seq < ?6) "
                           "ORDER BY s.seq DESC LIMIT ?7");
  s.bind(1, q.status)
      .bind(2, q.preset)
      .bind(3, q.label)
      .bind(4, q.created_after)
      .bind(5, q.created_before)
      .bind(6, q.before_seq)
      .bind(7, static_cast<std::int64_t>(q.limit) + 1);
  std::vector<SeriesRow> rows;
  while (s.step()) rows.push_back(read_series_row(s));
  return rows;
}

void SqliteStore::store_envelope_if_complete(const std::string& job_id) {
  std::optional<std::string> series;
  {
    Statement s = writer_->prepare("SELECT series_id FROM jobs WHERE id = ?1");
    s.bind(1, job_id);
    if (s.step()) series = s.text_or_null(0);
  }
  if (!series) return;
  std::vector<detail::SeriesJobResult> jobs;
  {
    Statement s = writer_->prepare(
        "SELECT j.id, j.status, j.request_json, r.content FROM jobs j LEFT JOIN results r "
        "ON r.job_id = j.id AND r.section = 'parameters' WHERE j.series_id = ?1 ORDER BY j.seq");
    s.bind(1, *series);
    while (s.step()) jobs.push_back({s.text(0), s.text(1), s.text(2), s.text_or_null(3)});
  }
  const std::optional<std::string> envelope = detail::envelope_if_complete(*series, jobs);
  if (!envelope) return;
  writer_->prepare("UPDATE series SET envelope_json = ?2 WHERE id = ?1")
      .bind(1, *series)
      .bind(2, *envelope)
      .run();
}

}  // namespace shearbox::server
