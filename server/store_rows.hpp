// What the store's implementations (sqlite_*store.cpp, pg_*store.cpp) share: the columns of a
// JobRow and a SeriesRow and their mapping from a result row (any row type with the accessors of
// the SQLite Statement: text, text_or_null, integer, real_or_null), and the series envelope
// built from its jobs' parameters. Not for use outside the stores.
#pragma once

#include <string>
#include <vector>

#include "api/series_envelope.hpp"
#include "server/store.hpp"

namespace shearbox::server::detail {

// Every column of JobRow, in the order read_job_row reads them (the same in both dialects).
constexpr const char* kJobColumns =
    "seq, id, status, preset, label, request_json, idempotency_key, body_hash, attempt, stage, "
    "fraction, displacement_mm, eta_s, created, started, finished, updated, error_json, "
    "summary_json, series_id, lease_node, lease_token, cancel_requested";

// The series columns with the status of the series_status view, as read_series_row reads them.
constexpr const char* kSeriesSelect =
    "SELECT s.seq, s.id, s.preset, s.label, s.request_json, s.idempotency_key, s.body_hash, "
    "s.created, s.envelope_json, v.status FROM series s JOIN series_status v ON v.id = s.id ";

// Where a running job goes when its lease is taken back (reaped, recovered, released), the SET
// list of one UPDATE in either dialect, `now` the placeholder of the time: back to the queue with
// attempt + 1, or to cancelled if a cancellation was asked for meanwhile. One statement, so a
// cancellation committed a moment before is always seen (on PostgreSQL a row that a
// request_cancel held locked is re-read after its commit, as READ COMMITTED does for the row an
// UPDATE waited for).
#define SHEARBOX_TAKE_BACK(now)                                                              \
  "status = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END, "             \
  "attempt = attempt + CASE WHEN cancel_requested = 1 THEN 0 ELSE 1 END, "                   \
  "finished = CASE WHEN cancel_requested = 1 THEN " now " ELSE finished END, updated = " now \
  ", stage = CASE WHEN cancel_requested = 1 THEN stage END, "                                \
  "fraction = CASE WHEN cancel_requested = 1 THEN fraction END, "                            \
  "displacement_mm = CASE WHEN cancel_requested = 1 THEN displacement_mm END, "              \
  "eta_s = NULL, lease_expires = NULL, "                                                     \
  "lease_node = CASE WHEN cancel_requested = 1 THEN lease_node END"

// What the statements of a reap or a recovery changed: every job, and the running ones put back
// in the queue among them.
struct TakenBack {
  int changed = 0, requeued = 0;
};

// "SELECT <every column of JobRow> FROM jobs <tail>".
inline std::string select_jobs(const char* tail) {
  return std::string("SELECT ") + kJobColumns + " FROM jobs " + tail;
}

template <class Row>
JobRow read_job_row(const Row& s) {
  JobRow r;
  r.seq = s.integer(0);
  r.id = s.text(1);
  r.status = s.text(2);
  r.preset = s.text_or_null(3);
  r.label = s.text(4);
  r.request_json = s.text(5);
  r.idempotency_key = s.text_or_null(6);
  r.body_hash = s.text_or_null(7);
  r.attempt = s.integer(8);
  r.stage = s.text_or_null(9);
  r.fraction = s.real_or_null(10);
  r.displacement_mm = s.real_or_null(11);
  r.eta_s = s.real_or_null(12);
  r.created = s.text(13);
  r.started = s.text_or_null(14);
  r.finished = s.text_or_null(15);
  r.updated = s.text(16);
  r.error_json = s.text_or_null(17);
  r.summary_json = s.text_or_null(18);
  r.series_id = s.text_or_null(19);
  r.lease_node = s.text_or_null(20);
  r.lease_token = s.integer(21);
  r.cancel_requested = s.integer(22) != 0;
  return r;
}

template <class Row>
SeriesRow read_series_row(const Row& s) {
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

// One job of a series as its envelope query reads it: id, status, the stored request and the
// parameters section (absent until the job succeeded).
struct SeriesJobResult {
  std::string id, status, request_json;
  std::optional<std::string> parameters_json;
};

// The envelope document of a series whose jobs are `jobs` (store.cpp): nullopt while one
// has not succeeded; the document (or {"error": ...} if the fit cannot be made) once all have.
std::optional<std::string> envelope_if_complete(const std::string& series_id,
                                                const std::vector<SeriesJobResult>& jobs);

}  // namespace shearbox::server::detail
