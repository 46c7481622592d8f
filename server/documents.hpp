// The JSON documents of the service as values: the job status document and its history form;
// sending RFC 9457 problems (built by api/problem.hpp) and JSON bodies.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api/problem.hpp"
#include "server/job_manager.hpp"
#include "server/store.hpp"

namespace httplib {
struct Response;
}

namespace shearbox::server {

// Sets status, Content-Type application/problem+json and the body.
void send_problem(httplib::Response& res, const nlohmann::json& problem);
void send_problem(httplib::Response& res, int status, const std::string& type,
                  const std::string& title, const std::string& detail);
void send_json(httplib::Response& res, int status, const nlohmann::json& body);

bool is_terminal(const std::string& status);

// The status document (GET /v1/jobs/{id}, docs/SERVICE.md); `live` overlays the in-memory progress
// of a running job. `with_request` false gives the lighter history item.
nlohmann::json status_document(const JobRow& row, const std::optional<LiveJob>& live,
                               bool with_request = true);

}  // namespace shearbox::server
