// The series routes (issue 25, POST /v1/series): submit a series of jobs, its status
// document with long-poll, the history, cancel and delete with its jobs, the envelope.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "api/series_envelope.hpp"
#include "api/series_spec.hpp"
#include "server/documents.hpp"
#include "server/route_helpers.hpp"
#include "server/series_document.hpp"
#include "server/service.hpp"
#include "server/text.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using httplib::Request;
using httplib::Response;
using Params = std::vector<std::string>;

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
    JobRow r;
    r.id = new_job_id();
    r.status = "queued";
    r.preset = j.preset;
    r.label = spec.label;
    r.request_json = to_json(j).dump();
    r.body_hash = fnv1a_hex(r.request_json);
    r.created = now;
    r.updated = now;
    r.series_id = s.id;
    jobs.push_back(std::move(r));
  }
  return {s, jobs};
}

}  // namespace

void Service::build_series_routes() {
  Store& store = *store_;
  JobManager& jobs = *jobs_;
  const ServiceConfig& cfg = config_;

  // The series document as it is now (live state first, then the rows, as for a job).
  auto document = [&store, &jobs](const std::string& id) -> std::optional<json> {
    const std::map<std::string, LiveJob> live = jobs.live_all();
    const std::optional<SeriesRow> s = store.get_series(id);
    if (!s) return std::nullopt;
    return series_document(*s, store.series_jobs(id), live);
  };

  routes_.push_back(
      {"POST",
       "/v1/series",
       "submitSeries",
       "Submit a test series: a base job spec and normal_stresses_kPa (3-10 distinct values); "
       "one job per stress, all or none; honours Idempotency-Key",
       {},
       {201, 200, 400, 409, 411, 413, 422, 429, 503},
       true,
       [&store, &jobs, &cfg, document](const Request& req, Response& res, const Params&) {
         const std::optional<json> body = json_body(req, res, "series spec");
         if (!body) return;
         SeriesSpec spec;
         try {
           spec = parse_series_spec(*body, cfg.jobs.limits);
         } catch (const SpecError& e) {
           return send_spec_errors(res, e, "series spec");
         }
         auto [series, rows] = new_series(spec);
         if (!read_idempotency_key(req, res, series.idempotency_key)) return;
         const JobManager::SubmitResult outcome = jobs.submit_series(series, rows);
         switch (outcome) {
           case JobManager::SubmitResult::created:
             res.set_header("Location", "/v1/series/" + series.id);
             return send_json(res, 201, series_document(series, rows, {}));
           case JobManager::SubmitResult::replayed:
             res.set_header("Location", "/v1/series/" + series.id);
             res.set_header("Idempotent-Replayed", "true");
             return send_json(res, 200, document(series.id).value_or(json::object()));
           case JobManager::SubmitResult::conflict: {
             json doc = problem(409, "/problems/idempotency-conflict",
                                "Idempotency-Key reused with a different request",
                                "the key was first used for series " + series.id +
                                    " with another series spec; use a new key for a new series");
             doc["series_id"] = series.id;
             return send_problem(res, doc);
           }
           case JobManager::SubmitResult::full:
           case JobManager::SubmitResult::stopping:
             return send_refusal(res, outcome, jobs.queue_limit(), cfg.retry_after_s,
                                 "a series of " + std::to_string(rows.size()) + " jobs");
         }
       },
       "SeriesSpec"});

  routes_.push_back({"GET",
                     "/v1/series",
                     "listSeries",
                     "Series history, newest first, with filters and cursor pagination",
                     history_parameters(),
                     {200, 400},
                     false,
                     [&store, &jobs](const Request& req, Response& res, const Params&) {
                       const std::optional<HistoryQuery> q = history_query(req, res);
                       if (!q) return;
                       const std::map<std::string, LiveJob> live = jobs.live_all();
                       std::vector<SeriesRow> rows = store.series_history(*q);
                       const bool more = rows.size() > static_cast<std::size_t>(q->limit);
                       if (more) rows.resize(static_cast<std::size_t>(q->limit));
                       json items = json::array();
                       for (const SeriesRow& s : rows)
                         items.push_back(series_document(s, store.series_jobs(s.id), live, false));
                       json body = {{"series", items}};
                       set_next_page(body, req, "/v1/series", more,
                                     rows.empty() ? 0 : rows.back().seq);
                       send_json(res, 200, body);
                     }});

  routes_.push_back(
      {"GET",
       "/v1/series/{id}",
       "getSeries",
       "Series status document with its jobs and, once all succeeded, the envelope; ETag / "
       "If-None-Match (304); ?wait_s long-poll",
       {{"wait_s", "integer",
         "hold the request until a job's status or stage changes, at most "
         "60 s"}},
       {200, 304, 400, 404},
       false,
       [&jobs, &cfg, document, this](const Request& req, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id)) return series_not_found(res, id);
         const std::optional<int> wait = int_param(req, res, "wait_s", 0, 0, cfg.max_wait_s);
         if (!wait) return;
         std::optional<json> doc = document(id);
         if (!doc) return series_not_found(res, id);
         if (*wait > 0 && !is_terminal((*doc)["status"].get<std::string>())) {
           // As for a job (routes.cpp): on a bounded share of the HTTP threads.
           if (long_polls_->fetch_add(1) < long_polls_limit_) {
             std::map<std::string, std::pair<std::string, std::string>> seen;
             for (const json& j : (*doc)["jobs"]) {
               const std::optional<LiveJob> live = jobs.live(j["id"].get<std::string>());
               if (live) seen[j["id"].get<std::string>()] = {live->status, live->stage};
             }
             if (!seen.empty())
               jobs.wait_for_any_change(
                   seen, std::chrono::steady_clock::now() + std::chrono::seconds(*wait));
             doc = document(id);
           }
           --*long_polls_;
           if (!doc) return series_not_found(res, id);
         }
         send_tagged(req, res, doc->dump(2) + "\n");
       }});

  routes_.push_back(
      {"POST",
       "/v1/series/{id}/cancel",
       "cancelSeries",
       "Cancel the series' queued and running jobs (202); 409 once all have finished",
       {},
       {202, 404, 409},
       false,
       [&store, &jobs, document](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id) || !store.get_series(id)) return series_not_found(res, id);
         int cancelled = 0;
         for (const JobRow& j : store.series_jobs(id)) {
           const JobManager::CancelResult r = jobs.cancel(j.id);
           if (r == JobManager::CancelResult::cancelled ||
               r == JobManager::CancelResult::cancelling)
             ++cancelled;
         }
         const std::optional<json> doc = document(id);
         if (!doc) return series_not_found(res, id);
         if (cancelled == 0) {
           json problem_doc = problem(409, "/problems/already-finished", "The series has finished",
                                      "every job of series " + id +
                                          " has finished; only queued or running jobs can be "
                                          "cancelled");
           problem_doc["series_status"] = (*doc)["status"];
           return send_problem(res, problem_doc);
         }
         spdlog::info("series series_id={} cancel_requested=true jobs={}", id, cancelled);
         res.set_header("Location", "/v1/series/" + id);
         send_json(res, 202, *doc);
       }});

  routes_.push_back(
      {"DELETE",
       "/v1/series/{id}",
       "deleteSeries",
       "Delete a finished series with its jobs and results (204); 409 while a job is queued or "
       "running",
       {},
       {204, 404, 409},
       false,
       [&store](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id)) return series_not_found(res, id);
         switch (store.remove_series(id)) {
           case Store::DeleteResult::deleted:
             res.status = 204;
             spdlog::info("series series_id={} transition=deleted", id);
             return;
           case Store::DeleteResult::not_found:
           case Store::DeleteResult::in_series:
             return series_not_found(res, id);
           case Store::DeleteResult::not_finished:
             return send_problem(res, 409, "/problems/not-finished", "The series has not finished",
                                 "cancel series " + id + " first (POST /v1/series/" + id +
                                     "/cancel), then delete it");
         }
       }});

  routes_.push_back(
      {"GET",
       "/v1/series/{id}/envelope",
       "getEnvelope",
       "The failure envelope: peak and critical-state fits (phi_deg, cohesion_kPa, r2, standard "
       "errors, the line through the origin) and points, as JSON or CSV (?format=csv)",
       {{"format", "string", "json (default) or csv"}},
       {200, 400, 404, 409},
       false,
       [&store](const Request& req, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id)) return series_not_found(res, id);
         if (req.has_param("format") && req.get_param_value("format") != "csv" &&
             req.get_param_value("format") != "json")
           return invalid_query(res, "format", "format must be json or csv");
         const std::optional<SeriesRow> s = store.get_series(id);
         if (!s) return series_not_found(res, id);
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
         if (wants_csv(req)) {
           res.set_header("Content-Disposition", "inline; filename=\"" + id + "-envelope.csv\"");
           res.set_content(envelope_csv(envelope), "text/csv; charset=utf-8; header=present");
           return;
         }
         json doc = envelope;
         doc["series_id"] = id;
         send_json(res, 200, doc);
       }});
}

}  // namespace shearbox::server
