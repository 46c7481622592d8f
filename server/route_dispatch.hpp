// The route table on httplib: one handler per route (path parameters in, Server-Timing out),
// 405 with Allow for a known path under another method, 404 for any other path; and the
// template matching that labels a request with its route.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "server/httplib_fwd.hpp"
#include "server/route_table.hpp"

namespace shearbox::server {

// Registers every route of the table, then the 405 and 404 answers; returns the distinct path
// templates in the table's order.
std::vector<std::string> register_routes(httplib::Server& svr, const std::vector<Route>& routes);

// Whether `path` fits the template, a "{name}" standing for one non-empty segment (the language
// of the routing regexes, without compiling a regex per request).
bool matches_template(std::string_view t, std::string_view path);

// The 404 problem for a path that names no resource.
void send_no_resource(httplib::Response& res, const std::string& path);

}  // namespace shearbox::server
