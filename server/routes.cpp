// The route table: every path and method the service answers, with its handler and the
// documentation the OpenAPI document is built from.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <map>
#include <sstream>

#include "api/job_spec.hpp"
#include "server/documents.hpp"
#include "server/migrations.hpp"
#include "server/route_helpers.hpp"
#include "server/service.hpp"
#include "server/text.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using httplib::Request;
using httplib::Response;
using Params = std::vector<std::string>;

namespace {

// The column names of the curves in their CSV order (the stored CSV's header row).
std::vector<std::string> csv_header(const std::string& csv) {
  std::vector<std::string> names;
  std::istringstream in(csv.substr(0, csv.find('\n')));
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  return names;
}

}  // namespace

std::optional<JobRow> Service::succeeded_job(Response& res, const std::string& id) const {
  if (!is_job_id(id)) {
    job_not_found(res, id);
    return std::nullopt;
  }
  std::optional<JobRow> row = store_->get(id);
  if (!row) {
    job_not_found(res, id);
    return std::nullopt;
  }
  if (row->status != "succeeded") {
    json doc =
        problem(409, "/problems/no-results", "The job has no results",
                "job " + id + " is " + row->status + "; results exist once it has succeeded");
    doc["job_status"] = row->status;
    send_problem(res, doc);
    return std::nullopt;
  }
  return row;
}

void Service::build_routes() {
  Store& store = *store_;
  JobManager& jobs = *jobs_;
  const ServiceConfig& cfg = config_;
  auto succeeded_job = [this](Response& res, const std::string& id) {
    return this->succeeded_job(res, id);
  };
  // A stored result section, or a 404 "not computed" when the analysis did not produce it.
  auto section = [&store, succeeded_job](Response& res, const std::string& id,
                                         const std::string& name) -> std::optional<std::string> {
    if (!succeeded_job(res, id)) return std::nullopt;
    std::optional<std::string> content = store.result(id, name);
    if (!content)
      send_problem(res, 404, "/problems/not-computed", "Not computed",
                   "job " + id + " has no " + name +
                       ": that analysis was switched off in the spec or is not available in "
                       "this version");
    return content;
  };

  routes_.push_back(
      {"POST",
       "/v1/jobs",
       "submitJob",
       "Submit a job: the job spec (a preset and/or fields); honours Idempotency-Key",
       {},
       {201, 200, 400, 409, 411, 413, 422, 429, 503},
       true,
       [&store, &jobs, &cfg](const Request& req, Response& res, const Params&) {
         const std::optional<json> body = json_body(req, res, "job spec");
         if (!body) return;
         JobSpec spec;
         try {
           spec = parse_job_spec(*body, cfg.jobs.limits);
         } catch (const SpecError& e) {
           return send_spec_errors(res, e, "job spec");
         }
         JobRow row;
         if (!read_idempotency_key(req, res, row.idempotency_key)) return;
         const std::string now = now_rfc3339();
         row.id = new_job_id();
         row.status = "queued";
         row.preset = spec.preset;
         row.label = spec.label;
         row.request_json = to_json(spec).dump();
         row.body_hash = fnv1a_hex(row.request_json);
         row.attempt = 1;
         row.created = now;
         row.updated = now;
         const JobManager::SubmitResult outcome = jobs.submit(row);
         switch (outcome) {
           case JobManager::SubmitResult::created:
           case JobManager::SubmitResult::replayed: {
             const bool created = outcome == JobManager::SubmitResult::created;
             res.set_header("Location", "/v1/jobs/" + row.id);
             if (!created) res.set_header("Idempotent-Replayed", "true");
             // A new job is answered as it was stored (queued), even if a worker has taken it in
             // the meantime; a replay shows the job as it is now.
             if (created) return send_json(res, 201, status_document(row, std::nullopt));
             const std::optional<LiveJob> live = jobs.live(row.id);
             const std::optional<JobRow> now_row = store.get(row.id);
             send_json(res, 200, status_document(now_row.value_or(row), live));
             return;
           }
           case JobManager::SubmitResult::conflict: {
             json doc = problem(409, "/problems/idempotency-conflict",
                                "Idempotency-Key reused with a different request",
                                "the key was first used for job " + row.id +
                                    " with another job spec; use a new key for a new job");
             doc["job_id"] = row.id;
             send_problem(res, doc);
             return;
           }
           case JobManager::SubmitResult::full:
           case JobManager::SubmitResult::stopping:
             return send_refusal(res, outcome, jobs.queue_limit(), cfg.retry_after_s, "a job");
         }
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs",
       "listJobs",
       "Job history, newest first, with filters and cursor pagination",
       history_parameters(),
       {200, 400},
       false,
       [&store, &jobs](const Request& req, Response& res, const Params&) {
         const std::optional<HistoryQuery> query = history_query(req, res);
         if (!query) return;
         const HistoryQuery& q = *query;
         const std::map<std::string, LiveJob> live = jobs.live_all();  // before the rows, as above
         std::vector<JobRow> rows = store.history(q);
         const bool more = rows.size() > static_cast<std::size_t>(q.limit);
         if (more) rows.resize(static_cast<std::size_t>(q.limit));
         json items = json::array();
         for (const JobRow& r : rows) {
           const auto it = live.find(r.id);
           items.push_back(status_document(
               r, it == live.end() ? std::nullopt : std::optional<LiveJob>(it->second), false));
         }
         json body = {{"jobs", items}};
         set_next_page(body, req, "/v1/jobs", more, rows.empty() ? 0 : rows.back().seq);
         send_json(res, 200, body);
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}",
       "getJob",
       "Status document; ETag / If-None-Match (304); ?wait_s long-poll",
       {{"wait_s", "integer", "hold the request until status or stage changes, at most 60 s"}},
       {200, 304, 400, 404},
       false,
       [&store, &jobs, &cfg, this](const Request& req, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id)) return job_not_found(res, id);
         const std::optional<int> wait = int_param(req, res, "wait_s", 0, 0, cfg.max_wait_s);
         if (!wait) return;
         // Live state first, then the row: a worker commits a job's end to the database before it
         // drops the live state, so this order never pairs a stale row with no live state.
         std::optional<LiveJob> live = jobs.live(id);
         std::optional<JobRow> row = store.get(id);
         if (!row) return job_not_found(res, id);
         std::string body = status_document(*row, live).dump(2) + "\n";
         // wait_s holds the request until the status or stage differs from what it is now (not
         // on every progress tick, which changes the ETag many times a second).
         if (*wait > 0 && live && !is_terminal(row->status)) {
           // Long-poll, on a bounded share of the HTTP threads so plain requests still get one.
           if (long_polls_->fetch_add(1) < long_polls_limit_) {
             jobs.wait_for_change(id, live->status, live->stage,
                                  std::chrono::steady_clock::now() + std::chrono::seconds(*wait));
             live = jobs.live(id);
             row = store.get(id);
             if (!row) {
               --*long_polls_;
               return job_not_found(res, id);
             }
             body = status_document(*row, live).dump(2) + "\n";
           }
           --*long_polls_;
         }
         send_tagged(req, res, body);
       }});

  routes_.push_back({"POST",
                     "/v1/jobs/{id}/cancel",
                     "cancelJob",
                     "Cancel a queued or running job (202); 409 once it has finished",
                     {},
                     {202, 404, 409},
                     false,
                     [&store, &jobs](const Request&, Response& res, const Params& p) {
                       const std::string& id = p.at(0);
                       if (!is_job_id(id)) return job_not_found(res, id);
                       switch (jobs.cancel(id)) {
                         case JobManager::CancelResult::not_found:
                           return job_not_found(res, id);
                         case JobManager::CancelResult::finished: {
                           const std::optional<JobRow> row = store.get(id);
                           json doc =
                               problem(409, "/problems/already-finished", "The job has finished",
                                       "job " + id + " is " + (row ? row->status : "gone") +
                                           "; only queued or running jobs can be cancelled");
                           doc["job_status"] = row ? json(row->status) : json(nullptr);
                           return send_problem(res, doc);
                         }
                         case JobManager::CancelResult::cancelled:
                         case JobManager::CancelResult::cancelling: {
                           const std::optional<LiveJob> live = jobs.live(id);
                           const std::optional<JobRow> row = store.get(id);
                           if (!row) return job_not_found(res, id);
                           res.set_header("Location", "/v1/jobs/" + id);
                           return send_json(res, 202, status_document(*row, live));
                         }
                       }
                     }});

  routes_.push_back(
      {"DELETE",
       "/v1/jobs/{id}",
       "deleteJob",
       "Delete a finished job and its results (204); 409 while queued or running",
       {},
       {204, 404, 409},
       false,
       [&store](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!is_job_id(id)) return job_not_found(res, id);
         switch (store.remove(id)) {
           case Store::DeleteResult::deleted:
             res.status = 204;
             spdlog::info("job job_id={} transition=deleted", id);
             return;
           case Store::DeleteResult::not_found:
             return job_not_found(res, id);
           case Store::DeleteResult::in_series:
             return send_problem(res, 409, "/problems/in-series", "The job belongs to a series",
                                 "job " + id +
                                     " is one specimen of a series; delete the "
                                     "series (DELETE /v1/series/{id}) to delete "
                                     "its jobs");
           case Store::DeleteResult::not_finished:
             return send_problem(
                 res, 409, "/problems/not-finished", "The job has not finished",
                 "cancel job " + id + " first (POST /v1/jobs/" + id + "/cancel), then delete it");
         }
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/curves",
       "getCurves",
       "Recorded curves as JSON columns with units, or CSV (Accept: text/csv or ?format=csv)",
       {{"format", "string", "json (default) or csv"},
        {"columns", "string", "comma-separated column names to keep"}},
       {200, 400, 404, 409},
       false,
       [&store, succeeded_job](const Request& req, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         if (!succeeded_job(res, id)) return;
         const std::optional<std::string> csv = store.result(id, "curves_csv");
         const std::optional<std::string> curves = store.result(id, "curves");
         if (!csv || !curves)
           return send_problem(res, 404, "/problems/not-computed", "Not computed",
                               "job " + id + " has no curves");
         const json doc = json::parse(*curves);
         const std::vector<std::string> all = csv_header(*csv);
         std::vector<std::string> names = all;
         if (req.has_param("columns")) {
           names.clear();
           std::istringstream in(req.get_param_value("columns"));
           for (std::string n; std::getline(in, n, ',');) {
             if (n.empty()) continue;
             if (!doc["columns"].contains(n)) {
               std::string allowed;
               for (const std::string& a : all) allowed += (allowed.empty() ? "" : ", ") + a;
               return invalid_query(res, "columns",
                                    "unknown column '" + n + "'; allowed: " + allowed);
             }
             names.push_back(n);
           }
           if (names.empty()) return invalid_query(res, "columns", "name at least one column");
         }
         if (req.has_param("format") && req.get_param_value("format") != "csv" &&
             req.get_param_value("format") != "json")
           return invalid_query(res, "format", "format must be json or csv");
         const bool selected = names != all;
         if (wants_csv(req)) {
           res.set_header("Content-Disposition", "inline; filename=\"" + id + "-curves.csv\"");
           if (!selected) {
             res.set_content(*csv, "text/csv; charset=utf-8; header=present");
             return;
           }
           std::ostringstream out;
           out.precision(10);
           for (std::size_t k = 0; k < names.size(); ++k) out << (k ? "," : "") << names[k];
           out << "\n";
           const std::size_t rows = doc["columns"][names[0]].size();
           for (std::size_t r = 0; r < rows; ++r) {
             for (std::size_t k = 0; k < names.size(); ++k) {
               const json& v = doc["columns"][names[k]][r];
               out << (k ? "," : "");
               if (v.is_number()) out << v.get<double>();
             }
             out << "\n";
           }
           res.set_content(out.str(), "text/csv; charset=utf-8; header=present");
           return;
         }
         json columns = json::object(), units = json::object();
         for (const std::string& n : names) {
           columns[n] = doc["columns"][n];
           units[n] = doc["units"].value(n, "");
         }
         send_json(res, 200,
                   {{"job_id", id}, {"order", names}, {"columns", columns}, {"units", units}});
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/parameters",
       "getParameters",
       "Derived strength and dilatancy parameters, each with unit (and displacement)",
       {},
       {200, 404, 409},
       false,
       [&store, section](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         const std::optional<std::string> text = section(res, id, "parameters");
         if (!text) return;
         const json params = json::parse(*text);
         const json units =
             json::parse(store.result(id, "parameter_units").value_or("{}"), nullptr, false);
         json out = json::object();
         for (const auto& [name, value] : params.items()) {
           json entry = {{"value", value},
                         {"unit", units.is_object() ? units.value(name, "") : ""}};
           // Where a value was taken at a point of the test, say where (MODEL.md §6); the
           // critical values are means over a window, given by where it began.
           const bool peak = name.rfind("peak_", 0) == 0 && name != "peak_displacement_mm" &&
                             name != "peak_vertical_displacement_mm";
           const bool critical = name.rfind("critical_", 0) == 0 && name != "critical_from_mm" &&
                                 name != "critical_state_reached" && name != "critical_source";
           if (peak && params.contains("peak_displacement_mm"))
             entry["displacement_mm"] = params["peak_displacement_mm"];
           if (critical && params.contains("critical_from_mm"))
             entry["from_displacement_mm"] = params["critical_from_mm"];
           out[name] = entry;
         }
         send_json(res, 200, {{"job_id", id}, {"parameters", out}});
       }});

  routes_.push_back({"GET",
                     "/v1/jobs/{id}/bands",
                     "getBands",
                     "Shear band orientations: theta_C and theta_R at peak, bands per snapshot",
                     {},
                     {200, 404, 409},
                     false,
                     [section](const Request&, Response& res, const Params& p) {
                       const std::optional<std::string> text = section(res, p.at(0), "bands");
                       if (!text) return;
                       send_json(res, 200, {{"job_id", p.at(0)}, {"bands", json::parse(*text)}});
                     }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/fields",
       "listFields",
       "Strain-field snapshots: index k and displacement of each",
       {},
       {200, 404, 409},
       false,
       [section](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         const std::optional<std::string> text = section(res, id, "fields");
         if (!text) return;
         const json fields = json::parse(*text);
         json list = json::array();
         for (std::size_t k = 0; k < fields.size(); ++k)
           list.push_back({{"k", k},
                           {"displacement_mm", fields[k].value("displacement_mm", json(nullptr))},
                           {"link", "/v1/jobs/" + id + "/fields/" + std::to_string(k)}});
         send_json(res, 200, {{"job_id", id}, {"snapshots", list}});
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/fields/{k}",
       "getField",
       "One strain-field snapshot (grid geometry, e12, volumetric, deviatoric) by index k",
       {},
       {200, 404, 409},
       false,
       [section](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         const std::optional<std::string> text = section(res, id, "fields");
         if (!text) return;
         const json fields = json::parse(*text);
         std::size_t k = 0;
         const std::string& ks = p.at(1);
         const auto [end, ec] = std::from_chars(ks.data(), ks.data() + ks.size(), k);
         if (ec != std::errc() || end != ks.data() + ks.size() || k >= fields.size())
           return send_problem(res, 404, "/problems/no-snapshot", "No such snapshot",
                               "snapshot k must be an index from 0 to " +
                                   std::to_string(fields.size()) + " (exclusive), got '" + ks +
                                   "'; GET /v1/jobs/" + id + "/fields lists them");
         json doc = fields[k];
         doc["job_id"] = id;
         doc["k"] = k;
         send_json(res, 200, doc);
       }});

  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/columns",
       "getColumns",
       "Displacement profiles of the marked particle columns per snapshot",
       {},
       {200, 404, 409},
       false,
       [section](const Request&, Response& res, const Params& p) {
         const std::optional<std::string> text = section(res, p.at(0), "columns");
         if (!text) return;
         send_json(res, 200, {{"job_id", p.at(0)}, {"snapshots", json::parse(*text)}});
       }});

  routes_.push_back({"GET",
                     "/v1/presets",
                     "listPresets",
                     "The paper's simulations A-K as full job specs",
                     {},
                     {200},
                     false,
                     [](const Request&, Response& res, const Params&) {
                       json list = json::array();
                       for (const std::string& name : preset_names())
                         list.push_back({{"name", name},
                                         {"spec", to_json(preset_spec(name))},
                                         {"link", "/v1/presets/" + name}});
                       send_json(res, 200, {{"presets", list}});
                     }});

  routes_.push_back({"GET",
                     "/v1/presets/{name}",
                     "getPreset",
                     "One preset as a full job spec",
                     {},
                     {200, 404},
                     false,
                     [](const Request&, Response& res, const Params& p) {
                       const auto& names = preset_names();
                       if (std::find(names.begin(), names.end(), p.at(0)) == names.end())
                         return send_problem(res, 404, "/problems/preset-not-found",
                                             "No such preset",
                                             "presets are A to K, got '" + p.at(0) + "'");
                       send_json(res, 200, to_json(preset_spec(p.at(0))));
                     }});

  routes_.push_back(
      {"GET",
       "/v1/health",
       "getHealth",
       "Liveness and readiness: database reachable, workers alive, queue depth",
       {},
       {200, 503},
       false,
       [&store, &jobs](const Request&, Response& res, const Params&) {
         const bool db = store.ping();
         const bool workers = jobs.workers_alive() == jobs.workers();
         send_json(res, db && workers ? 200 : 503,
                   {{"status", db && workers ? "ok" : "unavailable"},
                    {"database", {{"reachable", db}, {"schema_version", latest_schema_version()}}},
                    {"workers", {{"configured", jobs.workers()}, {"alive", jobs.workers_alive()}}},
                    {"running", jobs.running()},
                    {"queue", {{"depth", jobs.queue_depth()}, {"limit", jobs.queue_limit()}}}});
       }});

  routes_.push_back({"GET",
                     "/metrics",
                     "getMetrics",
                     "Prometheus text format: jobs, queue, engine speed, requests",
                     {},
                     {200},
                     false,
                     [&store, &jobs, this](const Request&, Response& res, const Params&) {
                       Metrics::Gauges g;
                       g.jobs_by_status = store.counts_by_status();
                       g.queue_depth = jobs.queue_depth();
                       g.queue_limit = jobs.queue_limit();
                       g.running = jobs.running();
                       g.workers = jobs.workers();
                       g.workers_alive = jobs.workers_alive();
                       res.set_content(metrics_.render(g), "text/plain; version=0.0.4");
                     }});

  routes_.push_back(
      {"GET",
       "/v1/openapi.json",
       "getOpenApi",
       "This OpenAPI 3 document",
       {},
       {200},
       false,
       [this](const Request&, Response& res, const Params&) { send_json(res, 200, openapi()); }});

  build_series_routes();
  build_export_routes();
  build_plot_routes();
  build_page_routes();
}

}  // namespace shearbox::server
