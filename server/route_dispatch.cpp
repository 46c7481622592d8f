#include "server/route_dispatch.hpp"

#include <httplib.h>

#include <chrono>
#include <map>
#include <set>

#include "server/documents.hpp"

namespace shearbox::server {

namespace {

constexpr const char* kMethods[] = {"GET", "POST", "PUT", "PATCH", "DELETE"};

// "/v1/jobs/{id}/fields/{k}" -> "/v1/jobs/([^/]+)/fields/([^/]+)" (and '.' escaped).
std::string route_regex(const std::string& path) {
  std::string out;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (path[k] == '{') {
      k = path.find('}', k);
      out += "([^/]+)";
    } else if (path[k] == '.') {
      out += "\\.";
    } else {
      out += path[k];
    }
  }
  return out;
}

// The httplib handler of a route: the path parameters from the regex, the handler's time as
// Server-Timing (the request log reads it back).
httplib::Server::Handler timed(Route::Handler handler) {
  return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::string> params;
    for (std::size_t k = 1; k < req.matches.size(); ++k) params.push_back(req.matches[k].str());
    handler(req, res, params);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    res.set_header("Server-Timing", "app;dur=" + std::to_string(ms));
  };
}

void add(httplib::Server& svr, const std::string& method, const std::string& pattern,
         httplib::Server::Handler h) {
  if (method == "GET") svr.Get(pattern, std::move(h));
  if (method == "POST") svr.Post(pattern, std::move(h));
  if (method == "PUT") svr.Put(pattern, std::move(h));
  if (method == "PATCH") svr.Patch(pattern, std::move(h));
  if (method == "DELETE") svr.Delete(pattern, std::move(h));
}

// A known path with another method: 405 with Allow (HEAD is GET's, answered by httplib).
void add_not_allowed(httplib::Server& svr, const std::string& path,
                     const std::set<std::string>& methods) {
  std::string allow;
  for (const std::string& m : methods) allow += (allow.empty() ? "" : ", ") + m;
  if (methods.count("GET") != 0) allow += ", HEAD";
  for (const char* m : kMethods) {
    if (methods.count(m) != 0) continue;
    add(svr, m, route_regex(path),
        timed([allow, m = std::string(m)](const httplib::Request& req, httplib::Response& res,
                                          const std::vector<std::string>&) {
          res.set_header("Allow", allow);
          send_problem(res, 405, "/problems/method-not-allowed", "Method not allowed",
                       m + " is not allowed on " + req.path + "; allowed: " + allow);
        }));
  }
}

}  // namespace

std::vector<std::string> register_routes(httplib::Server& svr, const std::vector<Route>& routes) {
  std::vector<std::string> paths;
  std::map<std::string, std::set<std::string>> allowed;  // path template -> methods
  for (const Route& r : routes) {
    add(svr, r.method, route_regex(r.path), timed(r.handler));
    if (allowed[r.path].empty()) paths.push_back(r.path);
    allowed[r.path].insert(r.method);
  }
  for (const auto& [path, methods] : allowed) add_not_allowed(svr, path, methods);
  for (const char* m : kMethods)
    add(svr, m, ".*",
        timed([](const httplib::Request& req, httplib::Response& res,
                 const std::vector<std::string>&) { send_no_resource(res, req.path); }));
  return paths;
}

bool matches_template(std::string_view t, std::string_view path) {
  std::size_t i = 0, j = 0;
  while (i < t.size() && j < path.size()) {
    if (t[i] == '{') {
      // A parameter takes the rest of the path segment less the template's literal suffix
      // ("{name}.svg").
      const std::size_t close = t.find('}', i);
      const std::size_t t_end = std::min(t.find('/', close), t.size());
      const std::string_view suffix = t.substr(close + 1, t_end - close - 1);
      const std::size_t end = std::min(path.find('/', j), path.size());
      if (end - j <= suffix.size() || path.substr(end - suffix.size(), suffix.size()) != suffix)
        return false;
      i = t_end;
      j = end;
    } else if (t[i++] != path[j++]) {
      return false;
    }
  }
  return i == t.size() && j == path.size();
}

void send_no_resource(httplib::Response& res, const std::string& path) {
  send_problem(res, 404, "/problems/not-found", "Not found",
               "no resource at " + path + "; see /v1/openapi.json");
}

}  // namespace shearbox::server
