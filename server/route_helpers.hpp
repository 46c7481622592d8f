// What the route files share: their vocabulary, query parameters with 400 problems, request
// bodies with 400/422 problems, the Idempotency-Key, admission refusals, the answers that are
// the same for a job and a series (404, idempotency conflict, delete), history filters and pages,
// ETag, CSV and SVG answers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
#include "server/httplib_fwd.hpp"
#include "server/job_manager.hpp"
#include "server/route_table.hpp"
#include "server/store.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using httplib::Request;
using httplib::Response;
using Params = std::vector<std::string>;  // a route's path parameters, in its template's order

// An integer query parameter in [lo, hi]; writes a 400 problem and returns nothing otherwise.
std::optional<int> int_param(const Request& req, Response& res, const char* name, int fallback,
                             int lo, int hi);
void invalid_query(Response& res, const std::string& name, const std::string& detail);
// ?format= is json or csv when given; writes a 400 problem otherwise.
bool json_or_csv_format(const Request& req, Response& res);
std::string percent_encode(const std::string& s);
// A strong ETag: the FNV-1a hash of the body, quoted.
std::string etag_of(const std::string& body);
// ?format=csv, or an Accept header that asks for text/csv and not JSON.
bool wants_csv(const Request& req);

// The request body as JSON, or a 400 problem (malformed or empty) and nothing.
std::optional<json> json_body(const Request& req, Response& res, const char* what);
// The 422 problem of a refused spec, one entry per field as a JSON pointer.
void send_spec_errors(Response& res, const SpecError& e, const char* what);
// The Idempotency-Key header: nothing when absent; false (a 400 written) when malformed.
bool read_idempotency_key(const Request& req, Response& res, std::optional<std::string>& key);
// The 429 (queue full) or 503 (stopping) answer of a refused submission.
void send_refusal(Response& res, JobManager::SubmitResult outcome, std::size_t queue_limit,
                  int retry_after_s, const std::string& what);
// The row of a job to submit, queued now; a series' jobs carry the series' label.
JobRow queued_job_row(const JobSpec& spec, const std::string& label, const std::string& now);

// The two resources a client submits, cancels and deletes, as their answers and logs name them.
struct Resource {
  const char* noun;        // "job"
  const char* collection;  // "/v1/jobs"
};
inline constexpr Resource kJob{"job", "/v1/jobs"};
inline constexpr Resource kSeries{"series", "/v1/series"};

// The 404 problem for an id that names no job (no series).
void not_found(Response& res, const Resource& what, const std::string& id);
// 201 (created) or 200 (an Idempotency-Key replayed) with the document and its Location.
void send_submitted(Response& res, const Resource& what, const std::string& id, bool created,
                    const json& doc);
// The 409 problem for an Idempotency-Key first used with another spec, naming that submission.
void send_idempotency_conflict(Response& res, const Resource& what, const std::string& id);
// The answer to a DELETE: 204 once removed, 404, or 409 while it has not finished.
void send_deletion(Response& res, Store::DeleteResult result, const Resource& what,
                   const std::string& id);

// The job if it has succeeded; otherwise answers 404 or 409 itself and returns nothing.
std::optional<JobRow> succeeded_job(Store& store, Response& res, const std::string& id);
// The series if there is one by that id; otherwise answers 404 itself and returns nothing.
std::optional<SeriesRow> find_series(Store& store, Response& res, const std::string& id);

// The query parameters of a history route (GET /v1/jobs, GET /v1/series), as OpenAPI lists them;
// history_query reads them.
std::vector<QueryParam> history_parameters();
// The history filters (status, preset, label, created_after, created_before, cursor, limit);
// writes a 400 problem and returns nothing for a bad one.
std::optional<HistoryQuery> history_query(const Request& req, Response& res);
// Cuts the rows the store read (at most limit + 1) to one page; true when more rows follow.
template <class Row>
bool cut_to_page(std::vector<Row>& rows, const HistoryQuery& q) {
  const bool more = rows.size() > static_cast<std::size_t>(q.limit);
  if (more) rows.resize(static_cast<std::size_t>(q.limit));
  return more;
}
// Sets next_cursor (and links.next, the same query with the cursor) of a page whose last row
// has `last_seq`, when `more` rows follow.
void set_next_page(json& body, const Request& req, const std::string& path, bool more,
                   std::int64_t last_seq);

// Answers 200 with the body and its ETag, or 304 when If-None-Match names it.
void send_tagged(const Request& req, Response& res, const std::string& body);
// Answers 200 with a CSV document shown in the browser under `filename`.
void send_csv(Response& res, const std::string& filename, const std::string& csv);
// Answers 200 with an SVG plot that the client may keep (results never change once stored) and
// that, opened on its own, may not run scripts or load anything.
void send_svg(Response& res, const std::string& svg);

}  // namespace shearbox::server
