// What the service refuses before any route runs (the pre-routing handler): a request without
// the bearer token, and request bodies it will not read (chunked, without or with a malformed
// Content-Length, over the size limit). Each writes its problem answer and returns true when it
// refuses.
#pragma once

#include "server/httplib_fwd.hpp"

namespace shearbox::server {

struct ServiceConfig;

// 401 unless the token is configured off, the path is served without it (`open_path`), or the
// request carries "Authorization: Bearer <token>".
bool refuse_unauthorised(const ServiceConfig& config, bool open_path, const httplib::Request& req,
                         httplib::Response& res);
// 411, 400 or 413 for a body the service does not read; gives a length-less request without a
// body an explicit "Content-Length: 0".
bool refuse_body(const ServiceConfig& config, const httplib::Request& req, httplib::Response& res);

}  // namespace shearbox::server
