// What the route files (routes.cpp for jobs, results, presets and health; series_routes.cpp)
// share: query parameters with 400 problems, request bodies with 400/422 problems, the
// Idempotency-Key, admission refusals, history filters and pages, and ETag answers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
#include "server/job_manager.hpp"
#include "server/service.hpp"  // QueryParam
#include "server/store.hpp"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace shearbox::server {

struct ServiceConfig;

// An integer query parameter in [lo, hi]; writes a 400 problem and returns nothing otherwise.
std::optional<int> int_param(const httplib::Request& req, httplib::Response& res, const char* name,
                             int fallback, int lo, int hi);
void invalid_query(httplib::Response& res, const std::string& name, const std::string& detail);
std::string percent_encode(const std::string& s);
// A strong ETag: the FNV-1a hash of the body, quoted.
std::string etag_of(const std::string& body);
// ?format=csv, or an Accept header that asks for text/csv and not JSON.
bool wants_csv(const httplib::Request& req);

// The request body as JSON, or a 400 problem (malformed or empty) and nothing.
std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res,
                                        const char* what);
// The 422 problem of a refused spec, one entry per field as a JSON pointer.
void send_spec_errors(httplib::Response& res, const SpecError& e, const char* what);
// The Idempotency-Key header: nothing when absent; false (a 400 written) when malformed.
bool read_idempotency_key(const httplib::Request& req, httplib::Response& res,
                          std::optional<std::string>& key);
// The 429 (queue full) or 503 (stopping) answer of a refused submission.
void send_refusal(httplib::Response& res, JobManager::SubmitResult outcome, std::size_t queue_limit,
                  int retry_after_s, const std::string& what);

// The history filters (status, preset, label, created_after, created_before, cursor, limit);
// writes a 400 problem and returns nothing for a bad one.
std::optional<HistoryQuery> history_query(const httplib::Request& req, httplib::Response& res);
// Sets next_cursor (and links.next, the same query with the cursor) of a page whose last row
// has `last_seq`, when `more` rows follow.
void set_next_page(nlohmann::json& body, const httplib::Request& req, const std::string& path,
                   bool more, std::int64_t last_seq);

// Answers 200 with the body and its ETag, or 304 when If-None-Match names it.
void send_tagged(const httplib::Request& req, httplib::Response& res, const std::string& body);

// Answers 200 with an SVG plot that the client may keep (results never change once stored) and
// that, opened on its own, may not run scripts or load anything.
void send_svg(httplib::Response& res, const std::string& svg);

// The 404 problem for a job id that names no job.
void job_not_found(httplib::Response& res, const std::string& id);
// The query parameters of a history route (GET /v1/jobs, GET /v1/series), as OpenAPI lists them;
// history_query reads them.
std::vector<QueryParam> history_parameters();
// The 404 problem for a series id that names no series.
void series_not_found(httplib::Response& res, const std::string& id);

}  // namespace shearbox::server
