// The job resource: submit (POST /v1/jobs), the history, the status document with its
// long-poll, cancel and delete.
#include <httplib.h>

#include <chrono>

#include "api/job_spec.hpp"
#include "server/documents.hpp"
#include "server/job_id.hpp"
#include "server/route_helpers.hpp"
#include "server/service.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

namespace {

void submit_job(const RouteContext& c, const Request& req, Response& res, const Params&) {
  const std::optional<json> body = json_body(req, res, "job spec");
  if (!body) return;
  JobSpec spec;
  try {
    spec = parse_job_spec(*body, c.config.jobs.limits);
  } catch (const SpecError& e) {
    return send_spec_errors(res, e, "job spec");
  }
  JobRow row = queued_job_row(spec, spec.label, now_rfc3339());
  if (!read_idempotency_key(req, res, row.idempotency_key)) return;
  const JobManager::SubmitResult outcome = c.jobs.submit(row);
  switch (outcome) {
    case JobManager::SubmitResult::created:
      // A new job is answered as it was stored (queued), even if a worker has taken it in the
      // meantime.
      return send_submitted(res, kJob, row.id, true, status_document(row, std::nullopt));
    case JobManager::SubmitResult::replayed: {
      // A replay shows the job as it is now (live state first, as GET /v1/jobs/{id}).
      const std::optional<LiveJob> live = c.jobs.live(row.id);
      const std::optional<JobRow> now_row = c.store.get(row.id);
      return send_submitted(res, kJob, row.id, false, status_document(now_row.value_or(row), live));
    }
    case JobManager::SubmitResult::conflict:
      return send_idempotency_conflict(res, kJob, row.id);
    case JobManager::SubmitResult::full:
    case JobManager::SubmitResult::stopping:
      return send_refusal(res, outcome, c.jobs.queue_limit(), c.config.retry_after_s, "a job");
  }
}

void list_jobs(const RouteContext& c, const Request& req, Response& res, const Params&) {
  const std::optional<HistoryQuery> q = history_query(req, res);
  if (!q) return;
  const std::map<std::string, LiveJob> live = c.jobs.live_all();  // before the rows, as below
  std::vector<JobRow> rows = c.store.history(*q);
  const bool more = cut_to_page(rows, *q);
  json items = json::array();
  for (const JobRow& r : rows) {
    const auto it = live.find(r.id);
    items.push_back(status_document(
        r, it == live.end() ? std::nullopt : std::optional<LiveJob>(it->second), false));
  }
  json body = {{"jobs", items}};
  set_next_page(body, req, "/v1/jobs", more, rows.empty() ? 0 : rows.back().seq);
  send_json(res, 200, body);
}

void get_job(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!is_job_id(id)) return not_found(res, kJob, id);
  const std::optional<int> wait = int_param(req, res, "wait_s", 0, 0, c.config.max_wait_s);
  if (!wait) return;
  // Live state first, then the row: a worker commits a job's end to the database before it
  // drops the live state, so this order never pairs a stale row with no live state.
  std::optional<LiveJob> live = c.jobs.live(id);
  std::optional<JobRow> row = c.store.get(id);
  if (!row) return not_found(res, kJob, id);
  std::string body = status_document(*row, live).dump(2) + "\n";
  // wait_s holds the request until the status or stage differs from what it is now (not on
  // every progress tick, which changes the ETag many times a second).
  // The job may run on another node: then the row is what this node shows and waits on.
  if (*wait > 0 && !is_terminal(row->status)) {
    const LongPolls::Slot slot(c.long_polls);
    if (slot.admitted()) {
      c.jobs.wait_for_change({{id, JobManager::shown(*row, live)}},
                             std::chrono::steady_clock::now() + std::chrono::seconds(*wait));
      live = c.jobs.live(id);
      row = c.store.get(id);
      if (!row) return not_found(res, kJob, id);
      body = status_document(*row, live).dump(2) + "\n";
    }
  }
  send_tagged(req, res, body);
}

void cancel_job(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!is_job_id(id)) return not_found(res, kJob, id);
  switch (c.jobs.cancel(id)) {
    case JobManager::CancelResult::not_found:
      return not_found(res, kJob, id);
    case JobManager::CancelResult::finished: {
      const std::optional<JobRow> row = c.store.get(id);
      json doc = problem(409, "/problems/already-finished", "The job has finished",
                         "job " + id + " is " + (row ? row->status : "gone") +
                             "; only queued or running jobs can be cancelled");
      doc["job_status"] = row ? json(row->status) : json(nullptr);
      return send_problem(res, doc);
    }
    case JobManager::CancelResult::cancelled:
    case JobManager::CancelResult::cancelling: {
      const std::optional<LiveJob> live = c.jobs.live(id);
      const std::optional<JobRow> row = c.store.get(id);
      if (!row) return not_found(res, kJob, id);
      res.set_header("Location", "/v1/jobs/" + id);
      return send_json(res, 202, status_document(*row, live));
    }
  }
}

void delete_job(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!is_job_id(id)) return not_found(res, kJob, id);
  const Store::DeleteResult result = c.store.remove(id);
  if (result == Store::DeleteResult::in_series)
    return send_problem(res, 409, "/problems/in-series", "The job belongs to a series",
                        "job " + id +
                            " is one specimen of a series; delete the series (DELETE "
                            "/v1/series/{id}) to delete its jobs");
  send_deletion(res, result, kJob, id);
}

}  // namespace

std::vector<Route> job_routes(const RouteContext& c) {
  return {
      {.method = "POST",
       .path = "/v1/jobs",
       .operation_id = "submitJob",
       .summary = "Submit a job: the job spec (a preset and/or fields); honours Idempotency-Key",
       .responses = {201, 200, 400, 409, 411, 413, 422, 429, 503},
       .json_body = true,
       .handler = bind_handler(c, submit_job)},
      {.method = "GET",
       .path = "/v1/jobs",
       .operation_id = "listJobs",
       .summary = "Job history, newest first, with filters and cursor pagination",
       .query = history_parameters(),
       .responses = {200, 400},
       .handler = bind_handler(c, list_jobs)},
      {.method = "GET",
       .path = "/v1/jobs/{id}",
       .operation_id = "getJob",
       .summary = "Status document; ETag / If-None-Match (304); ?wait_s long-poll",
       .query = {{"wait_s", "integer",
                  "hold the request until status or stage changes, at most 60 s"}},
       .responses = {200, 304, 400, 404},
       .handler = bind_handler(c, get_job)},
      {.method = "POST",
       .path = "/v1/jobs/{id}/cancel",
       .operation_id = "cancelJob",
       .summary = "Cancel a queued or running job (202); 409 once it has finished",
       .responses = {202, 404, 409},
       .handler = bind_handler(c, cancel_job)},
      {.method = "DELETE",
       .path = "/v1/jobs/{id}",
       .operation_id = "deleteJob",
       .summary = "Delete a finished job and its results (204); 409 while queued or running",
       .responses = {204, 404, 409},
       .handler = bind_handler(c, delete_job)},
  };
}

}  // namespace shearbox::server
