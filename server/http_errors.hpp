// Problem documents for what no route answers: httplib's own error answers (a bad request line,
// the form-body cap, ...), which come with an empty body, and exceptions thrown by a handler.
#pragma once

#include <exception>

#include "server/httplib_fwd.hpp"

namespace shearbox::server {

struct ServiceConfig;

// The error handler: a problem document for an answer whose body is still empty.
void answer_http_error(const ServiceConfig& config, const httplib::Request& req,
                       httplib::Response& res);
// The exception handler: 503 with Retry-After when SQLite was busy, else 500; the exception's
// text goes to the log only.
void answer_exception(const httplib::Request& req, httplib::Response& res, std::exception_ptr ep);

}  // namespace shearbox::server
