// The PostgreSQL store's series functions (store.hpp, "series"): the series table of
// migrations/postgresql/004_series.sql, its status view, and the envelope written with the last
// job.
#include "server/pg_store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::kSeriesSelect;
using detail::read_series_row;

namespace {

std::vector<SeriesRow> series_rows(const PgResult& r) {
  std::vector<SeriesRow> rows;
  for (int i = 0; i < r.rows(); ++i) rows.push_back(read_series_row(PgRow(r, i)));
  return rows;
}

std::optional<SeriesRow> first(std::vector<SeriesRow> rows) {
  if (rows.empty()) return std::nullopt;
  return std::move(rows.front());
}

}  // namespace

void PgStore::insert_series(const SeriesRow& r, const std::vector<JobRow>& jobs) {
  Lease c = lease();
  PgTransaction tx(*c);
  c->run(
      "INSERT INTO series (id, preset, label, request_json, idempotency_key, body_hash, created) "
      "VALUES ($1, $2, $3, $4, $5, $6, $7)",
      r.id, r.preset, r.label, r.request_json, r.idempotency_key, r.body_hash, r.created);
  for (const JobRow& j : jobs) detail::insert_pg_job(*c, j);
  tx.commit();
}

Store::DeleteResult PgStore::remove_series(const std::string& id) {
  Lease c = lease();
  PgTransaction tx(*c);
  if (c->run("SELECT 1 FROM series WHERE id = $1 FOR UPDATE", id).rows() == 0)
    return DeleteResult::not_found;
  // A finished job never runs again, so no job can start between this check and the DELETEs.
  if (c->run("SELECT 1 FROM jobs WHERE series_id = $1 AND status IN ('queued', 'running')", id)
          .rows() > 0)
    return DeleteResult::not_finished;
  c->run("DELETE FROM results WHERE job_id IN (SELECT id FROM jobs WHERE series_id = $1)", id);
  c->run("DELETE FROM jobs WHERE series_id = $1", id);
  c->run("DELETE FROM series WHERE id = $1", id);
  tx.commit();
  return DeleteResult::deleted;
}

std::optional<SeriesRow> PgStore::get_series(const std::string& id) {
  Lease c = lease();
  return first(series_rows(c->run((std::string(kSeriesSelect) + "WHERE s.id = $1").c_str(), id)));
}

std::optional<SeriesRow> PgStore::find_series_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  return first(series_rows(
      c->run((std::string(kSeriesSelect) + "WHERE s.idempotency_key = $1").c_str(), key)));
}

std::vector<JobRow> PgStore::series_jobs(const std::string& series_id) {
  Lease c = lease();
  return detail::pg_job_rows(
      c->run(detail::select_jobs("WHERE series_id = $1 ORDER BY seq").c_str(), series_id));
}

std::vector<SeriesRow> PgStore::series_history(const HistoryQuery& q) {
  static const std::string sql =
      std::string(kSeriesSelect) +
      "WHERE ($1::text IS NULL OR v.status = $1) AND ($2::text IS NULL OR s.preset = $2) "
      "AND ($3::text IS NULL OR s.label = $3) AND ($4::text IS NULL OR s.created > $4) "
      "AND ($5::text IS NULL OR s.created < $5) AND ($6::bigint IS NULL OR s.seq < $6) "
      "ORDER BY s.seq DESC LIMIT $7::bigint";
  Lease c = lease();
  return series_rows(c->run(sql.c_str(), q.status, q.preset, q.label, q.created_after,
                            q.created_before, q.before_seq,
                            static_cast<std::int64_t>(q.limit) + 1));
}

void PgStore::store_envelope_if_complete(PgConnection& db, const std::string& series_id) {
  const PgResult r = db.run(
      "SELECT j.id, j.status, j.request_json, r.content FROM jobs j LEFT JOIN results r "
      "ON r.job_id = j.id AND r.section = 'parameters' WHERE j.series_id = $1 ORDER BY j.seq",
      series_id);
  std::vector<detail::SeriesJobResult> jobs;
  for (int i = 0; i < r.rows(); ++i) {
    const PgRow row(r, i);
    jobs.push_back({row.text(0), row.text(1), row.text(2), row.text_or_null(3)});
  }
  const std::optional<std::string> envelope = detail::envelope_if_complete(series_id, jobs);
  if (envelope) db.run("UPDATE series SET envelope_json = $2 WHERE id = $1", series_id, *envelope);
}

}  // namespace shearbox::server
