// The store's series functions (store.hpp, "series"): the series table of
// migrations/004_series.sql, its status view, and the envelope written with the last job.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "api/series_envelope.hpp"
#include "server/store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using json = nlohmann::json;

namespace {

constexpr const char* kSeriesSelect =
    "SELECT s.seq, s.id, s.preset, s.label, s.request_json, s.idempotency_key, s.body_hash, "
    "s.created, s.envelope_json, v.status FROM series s JOIN series_status v ON v.id = s.id ";

SeriesRow read_series(const Statement& s) {
  SeriesRow r;
  r.seq = s.integer(0);
  r.id = s.text(1);
  r.preset = s.text_or_null(2);
  r.label = s.text(3);
  r.request_json = s.text(4);
  r.idempotency_key = s.text_or_null(5);
  r.body_hash = s.text_or_null(6);
  r.created = s.text(7);
  r.envelope_json = s.text_or_null(8);
  r.status = s.text(9);
  return r;
}

}  // namespace

void Store::insert_series(const SeriesRow& r, const std::vector<JobRow>& jobs) {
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
  for (const JobRow& j : jobs) detail::insert_job(*writer_, j);
  tx.commit();
}

Store::DeleteResult Store::remove_series(const std::string& id) {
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

std::optional<SeriesRow> Store::get_series(const std::string& id) {
  Lease c = lease();
  Statement s = c->prepare(std::string(kSeriesSelect) + "WHERE s.id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_series(s);
}

std::optional<SeriesRow> Store::find_series_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  Statement s = c->prepare(std::string(kSeriesSelect) + "WHERE s.idempotency_key = ?1");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return read_series(s);
}

std::vector<JobRow> Store::series_jobs(const std::string& series_id) {
  Lease c = lease();
  Statement s = c->prepare(detail::select_jobs("WHERE series_id = ?1 ORDER BY seq"));
  s.bind(1, series_id);
  std::vector<JobRow> rows;
  while (s.step()) rows.push_back(detail::read_job_row(s));
  return rows;
}

std::vector<SeriesRow> Store::series_history(const HistoryQuery& q) {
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
  while (s.step()) rows.push_back(read_series(s));
  return rows;
}

void Store::store_envelope_if_complete(const std::string& job_id) {
  std::optional<std::string> series;
  {
    Statement s = writer_->prepare("SELECT series_id FROM jobs WHERE id = ?1");
    s.bind(1, job_id);
    if (s.step()) series = s.text_or_null(0);
  }
  if (!series) return;
  std::vector<SeriesMember> members;
  {
    Statement s = writer_->prepare(
        "SELECT j.id, j.status, j.request_json, r.content FROM jobs j LEFT JOIN results r "
        "ON r.job_id = j.id AND r.section = 'parameters' WHERE j.series_id = ?1 ORDER BY j.seq");
    s.bind(1, *series);
    while (s.step()) {
      if (s.text(1) != "succeeded") return;  // not the last one yet
      const json request = json::parse(s.text(2));
      members.push_back({s.text(0), request.at("test").at("normal_stress_kPa").get<double>(),
                         json::parse(s.text_or_null(3).value_or("null"))});
    }
  }
  std::sort(members.begin(), members.end(), [](const SeriesMember& a, const SeriesMember& b) {
    return a.normal_stress_kPa < b.normal_stress_kPa;
  });
  json envelope;
  try {
    envelope = envelope_document(members);
  } catch (const std::exception& e) {
    // Cannot happen for a series the API accepted (3+ distinct stresses, each job a peak); if
    // it does, the series says why instead of undoing the job's results.
    envelope = {{"error", e.what()}};
    spdlog::error("series series_id={} envelope_error=\"{}\"", *series, e.what());
  }
  writer_->prepare("UPDATE series SET envelope_json = ?2 WHERE id = ?1")
      .bind(1, *series)
      .bind(2, envelope.dump())
      .run();
  if (envelope.contains("peak"))
    spdlog::info(
        "series series_id={} transition=succeeded peak_phi_deg={:.2f} "
        "peak_cohesion_kPa={:.2f}",
        *series, envelope["peak"]["phi_deg"].get<double>(),
        envelope["peak"]["cohesion_kPa"].get<double>());
}

}  // namespace shearbox::server
