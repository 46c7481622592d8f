// The route table: every method and path the service answers, with its handler and the
// documentation the OpenAPI document is built from. One table drives the routing, the 405
// answers and the OpenAPI document, so the document lists exactly what is served. Each resource
// file (job_routes.cpp, result_routes.cpp, ...) writes its rows; route_table() joins them.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/httplib_fwd.hpp"

namespace shearbox::server {

class JobManager;
class Metrics;
class Store;
struct ServiceConfig;

struct QueryParam {
  std::string name, type, description;
};

// One route: method, OpenAPI path template ("/v1/jobs/{id}"), the documentation the OpenAPI
// document is built from, and the handler. The routing regex is derived from the template.
struct Route {
  using Handler = std::function<void(const httplib::Request&, httplib::Response&,
                                     const std::vector<std::string>& path_params)>;
  std::string method;
  std::string path;
  std::string operation_id;
  std::string summary;
  std::vector<QueryParam> query{};  // none unless given
  std::vector<int> responses;
  bool json_body = false;  // takes a spec as its request body
  Handler handler;
  std::string body_schema = "JobSpec";  // the request body's schema in the OpenAPI document
  std::string content_type = "application/json";  // of a 2xx body, for the OpenAPI document
  // Served without the bearer token: the pages' static shells and assets, which hold no data
  // (their script asks for the token and sends it with every API request; docs/SERVICE.md).
  bool open = false;
};

// Long-polls (?wait_s) hold an HTTP thread each; they get a bounded share of the pool so that
// plain requests still find a thread. A Slot holds one place while it lives.
class LongPolls {
 public:
  explicit LongPolls(int limit) : limit_(limit) {}

  class Slot {
   public:
    explicit Slot(LongPolls& polls)
        : count_(polls.count_), admitted_(count_.fetch_add(1) < polls.limit_) {}
    ~Slot() { --count_; }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    // False when every place is taken: answer at once instead of waiting.
    bool admitted() const { return admitted_; }

   private:
    std::atomic<int>& count_;
    bool admitted_;
  };

 private:
  std::atomic<int> count_{0};
  int limit_;
};

// What a handler works with: the service's parts, which outlive the route table.
struct RouteContext {
  Store& store;
  JobManager& jobs;
  const ServiceConfig& config;
  Metrics& metrics;
  LongPolls& long_polls;
  std::function<nlohmann::json()> openapi;  // the document of this table
};

// A named handler and the route's handler that calls it with the context.
using NamedHandler = void (*)(const RouteContext&, const httplib::Request&, httplib::Response&,
                              const std::vector<std::string>&);
inline Route::Handler bind_handler(const RouteContext& c, NamedHandler h) {
  return [c, h](const httplib::Request& req, httplib::Response& res,
                const std::vector<std::string>& p) { h(c, req, res, p); };
}

// The rows of each resource, in the order route_table() joins them.
std::vector<Route> job_routes(const RouteContext& c);      // job_routes.cpp
std::vector<Route> result_routes(const RouteContext& c);   // result_routes.cpp
std::vector<Route> service_routes(const RouteContext& c);  // service_routes.cpp
std::vector<Route> series_routes(const RouteContext& c);   // series_routes.cpp
std::vector<Route> export_routes(const RouteContext& c);   // export_routes.cpp
std::vector<Route> plot_routes(const RouteContext& c);     // plot_routes.cpp
std::vector<Route> page_routes(const RouteContext& c);     // page_routes.cpp

// The whole table.
std::vector<Route> route_table(const RouteContext& c);

}  // namespace shearbox::server
