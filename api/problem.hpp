// RFC 9457 problem documents, one builder for the service's answers (server/documents.hpp sends
// them), the stored errors of failed jobs and the command line's messages on stderr.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"

namespace shearbox {

// {type, title, status, detail}: `type` a relative URI "/problems/<slug>", `title` the same for
// every occurrence of the type, `detail` this occurrence. Extension members (errors, quantity,
// limit, ...) are set on the returned object.
nlohmann::json problem(int status, const std::string& type, const std::string& title,
                       const std::string& detail);

// The 422 problem of a refused spec: the title "The <what> is invalid" and one entry of `errors`
// per field, as a JSON pointer into the request with its message.
nlohmann::json invalid_spec_problem(const SpecError& e, const std::string& what,
                                    const std::string& detail);

}  // namespace shearbox
