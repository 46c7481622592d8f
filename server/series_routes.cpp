// The series resource (POST /v1/series): submit a series of jobs, its status document with
// long-poll, the history, cancel and delete with its jobs, the envelope.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "api/series_envelope.hpp"
#include "api/series_spec.hpp"
#include "server/content_hash.hpp"
#include "server/documents.hpp"
#include "server/job_id.hpp"
#include "server/route_helpers.hpp"
#include "server/series_document.hpp"
#include "server/service.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

namespace {

// The stored series and one job row per stress, as POST /v1/series stores them.
std::pair<SeriesRow, std::vector<JobRow>> new_series(const SeriesSpec& spec) {
  const std::string now = now_rfc3339();
  SeriesRow s;
  s.id = new_job_id();
  s.preset = spec.preset;
  s.label = spec.label;
  s.request_json = to_json(spec).dump();
  s.body_hash = fnv1a_hex(s.request_json);
  s.created = now;
  s.status = "queued";
  std::vector<JobRow> jobs;
  for (const JobSpec& j : spec.jobs) {
    jobs.push_back(queued_job_row(j, spec.label, now));
    jobs.back().series_id = s.id;
  }
  return {s, jobs};
}

// The series document as it is now (live state first, then the rows, as for a job).
std::optional<json> series_now(const RouteContext& c, const std::string& id) {
  const std::map<std::string, LiveJob> live = c.jobs.live_all();
  const std::optional<SeriesRow> s = c.store.get_series(id);
  if (!s) return std::nullopt;
  return series_document(*s, c.store.series_jobs(id), live);
}

void submit_series(const RouteContext& c, const Request& req, Response& res, const Params&) {
  const std::optional<json> body = json_body(req, res, "series spec");
  if (!body) return;
  SeriesSpec spec;
  try {
    spec = parse_series_spec(*body, c.config.jobs.limits);
  } catch (const SpecError& e) {
    return send_spec_errors(res, e, "series spec");
  }
  auto [series, rows] = new_series(spec);
  if (!read_idempotency_key(req, res, series.idempotency_key)) return;
  const JobManager::SubmitResult outcome = c.jobs.submit_series(series, rows);
  switch (outcome) {
    case JobManager::SubmitResult::created:
      return send_submitted(res, kSeries, series.id, true, series_document(series, rows, {}));
    case JobManager::SubmitResult::replayed:
      return send_submitted(res, kSeries, series.id, false,
                            series_now(c, series.id).value_or(json::object()));
    case JobManager::SubmitResult::conflict:
      return send_idempotency_conflict(res, kSeries, series.id);
    case JobManager::SubmitResult::full:
    case JobManager::SubmitResult::stopping:
      return send_refusal(res, outcome, c.jobs.queue_limit(), c.config.retry_after_s,
                          "a series of " + std::to_string(rows.size()) + " jobs");
  }
}

void list_series(const RouteContext& c, const Request& req, Response& res, const Params&) {
  const std::optional<HistoryQuery> q = history_query(req, res);
  if (!q) return;
  const std::map<std::string, LiveJob> live = c.jobs.live_all();
  std::vector<SeriesRow> rows = c.store.series_history(*q);
  const bool more = cut_to_page(rows, *q);
  json items = json::array();
  for (const SeriesRow& s : rows)
    items.push_back(series_document(s, c.store.series_jobs(s.id), live, false));
  json body = {{"series", items}};
  set_next_page(body, req, "/v1/series", more, rows.empty() ? 0 : rows.back().seq);
  send_json(res, 200, body);
}

// Waits until a job of the series changes status or stage, or until the deadline.
void wait_for_series(const RouteContext& c, const json& doc,
                     std::chrono::steady_clock::time_point deadline) {
  // What the document showed of each unfinished job, whichever node runs it.
  std::map<std::string, JobManager::Shown> seen;
  for (const json& j : doc["jobs"]) {
    const std::string status = j["status"].get<std::string>();
    if (is_terminal(status)) continue;
    const json& stage = j["progress"]["stage"];
    seen[j["id"].get<std::string>()] = {status, stage.is_string() ? stage.get<std::string>() : ""};
  }
  if (!seen.empty()) c.jobs.wait_for_change(seen, deadline);
}

void get_series(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!is_job_id(id)) return not_found(res, kSeries, id);
  const std::optional<int> wait = int_param(req, res, "wait_s", 0, 0, c.config.max_wait_s);
  if (!wait) return;
  std::optional<json> doc = series_now(c, id);
  if (!doc) return not_found(res, kSeries, id);
  if (*wait > 0 && !is_terminal((*doc)["status"].get<std::string>())) {
    const LongPolls::Slot slot(c.long_polls);
    if (slot.admitted()) {
      wait_for_series(c, *doc, std::chrono::steady_clock::now() + std::chrono::seconds(*wait));
      doc = series_now(c, id);
    }
    if (!doc) return not_found(res, kSeries, id);
  }
  send_tagged(req, res, doc->dump(2) + "\n");
}

void cancel_series(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!find_series(c.store, res, id)) return;
  // The queued jobs first: a running job stopped first would free its worker, which could
  // claim and start a sibling before that sibling's cancel arrives.
  std::vector<JobRow> jobs = c.store.series_jobs(id);
  std::stable_partition(jobs.begin(), jobs.end(),
                        [](const JobRow& j) { return j.status != "running"; });
  int cancelled = 0;
  for (const JobRow& j : jobs) {
    const JobManager::CancelResult r = c.jobs.cancel(j.id);
    if (r == JobManager::CancelResult::cancelled || r == JobManager::CancelResult::cancelling)
      ++cancelled;
  }
  const std::optional<json> doc = series_now(c, id);
  if (!doc) return not_found(res, kSeries, id);
  if (cancelled == 0) {
    json problem_doc = problem(409, "/problems/already-finished", "The series has finished",
                               "every job of series " + id +
                                   " has finished; only queued or running jobs can be cancelled");
    problem_doc["series_status"] = (*doc)["status"];
    return send_problem(res, problem_doc);
  }
  spdlog::info("series series_id={} cancel_requested=true jobs={}", id, cancelled);
  res.set_header("Location", "/v1/series/" + id);
  send_json(res, 202, *doc);
}

void delete_series(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!is_job_id(id)) return not_found(res, kSeries, id);
  send_deletion(res, c.store.remove_series(id), kSeries, id);
}

void get_envelope(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  // A malformed id is a 404 before a bad ?format= is a 400.
  if (!is_job_id(id)) return not_found(res, kSeries, id);
  if (!json_or_csv_format(req, res)) return;
  const std::optional<SeriesRow> s = find_series(c.store, res, id);
  if (!s) return;
  if (s->status != "succeeded" || !s->envelope_json) {
    json doc = problem(409, "/problems/no-envelope", "The series has no envelope yet",
                       "series " + id + " is " + s->status +
                           "; the envelope is fitted once every job has succeeded");
    doc["series_status"] = s->status;
    return send_problem(res, doc);
  }
  const json envelope = json::parse(*s->envelope_json);
  if (envelope.contains("error"))
    return send_problem(
        res, 404, "/problems/not-computed", "Not computed",
        "series " + id + " has no envelope: " + envelope["error"].get<std::string>());
  if (wants_csv(req)) return send_csv(res, id + "-envelope.csv", envelope_csv(envelope));
  json doc = envelope;
  doc["series_id"] = id;
  send_json(res, 200, doc);
}

}  // namespace

std::vector<Route> series_routes(const RouteContext& c) {
  return {
      {.method = "POST",
       .path = "/v1/series",
       .operation_id = "submitSeries",
       .summary = "Submit a test series: a base job spec and normal_stresses_kPa (3-10 distinct "
                  "values); one job per stress, all or none; honours Idempotency-Key",
       .responses = {201, 200, 400, 409, 411, 413, 422, 429, 503},
       .json_body = true,
       .handler = bind_handler(c, submit_series),
       .body_schema = "SeriesSpec"},
      {.method = "GET",
       .path = "/v1/series",
       .operation_id = "listSeries",
       .summary = "Series history, newest first, with filters and cursor pagination",
       .query = history_parameters(),
       .responses = {200, 400},
       .handler = bind_handler(c, list_series)},
      {.method = "GET",
       .path = "/v1/series/{id}",
       .operation_id = "getSeries",
       .summary = "Series status document with its jobs and, once all succeeded, the envelope; "
                  "ETag / If-None-Match (304); ?wait_s long-poll",
       .query = {{"wait_s", "integer",
                  "hold the request until a job's status or stage changes, at most 60 s"}},
       .responses = {200, 304, 400, 404},
       .handler = bind_handler(c, get_series)},
      {.method = "POST",
       .path = "/v1/series/{id}/cancel",
       .operation_id = "cancelSeries",
       .summary = "Cancel the series' queued and running jobs (202); 409 once all have finished",
       .responses = {202, 404, 409},
       .handler = bind_handler(c, cancel_series)},
      {.method = "DELETE",
       .path = "/v1/series/{id}",
       .operation_id = "deleteSeries",
       .summary = "Delete a finished series with its jobs and results (204); 409 while a job is "
                  "queued or running",
       .responses = {204, 404, 409},
       .handler = bind_handler(c, delete_series)},
      {.method = "GET",
       .path = "/v1/series/{id}/envelope",
       .operation_id = "getEnvelope",
       .summary = "The failure envelope: peak and critical-state fits (phi_deg, cohesion_kPa, r2, "
                  "standard errors, the line through the origin) and points, as JSON or CSV "
                  "(?format=csv)",
       .query = {{"format", "string", "json (default) or csv"}},
       .responses = {200, 400, 404, 409},
       .handler = bind_handler(c, get_envelope)},
  };
}

}  // namespace shearbox::server
