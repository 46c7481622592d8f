// The service's own resources: the presets, health, the Prometheus metrics and the OpenAPI
// document.
#include <httplib.h>

#include <algorithm>

#include "api/job_spec.hpp"
#include "server/documents.hpp"
#include "server/metrics.hpp"
#include "server/migrations.hpp"
#include "server/route_helpers.hpp"

namespace shearbox::server {

namespace {

void list_presets(const RouteContext&, const Request&, Response& res, const Params&) {
  json list = json::array();
  for (const std::string& name : preset_names())
    list.push_back(
        {{"name", name}, {"spec", to_json(preset_spec(name))}, {"link", "/v1/presets/" + name}});
  send_json(res, 200, {{"presets", list}});
}

void get_preset(const RouteContext&, const Request&, Response& res, const Params& p) {
  const auto& names = preset_names();
  if (std::find(names.begin(), names.end(), p.at(0)) == names.end())
    return send_problem(res, 404, "/problems/preset-not-found", "No such preset",
                        "presets are A to K, got '" + p.at(0) + "'");
  send_json(res, 200, to_json(preset_spec(p.at(0))));
}

void get_health(const RouteContext& c, const Request&, Response& res, const Params&) {
  const bool db = c.store.ping();
  const bool workers = c.jobs.workers_alive() == c.jobs.workers();
  send_json(
      res, db && workers ? 200 : 503,
      {{"status", db && workers ? "ok" : "unavailable"},
       {"database",
        {{"kind", c.store.kind()}, {"reachable", db}, {"schema_version", latest_schema_version()}}},
       {"node", c.jobs.node()},
       {"workers", {{"configured", c.jobs.workers()}, {"alive", c.jobs.workers_alive()}}},
       {"running", c.jobs.running()},
       {"running_jobs", c.jobs.running_ids()},
       {"queue", {{"depth", c.jobs.queue_depth()}, {"limit", c.jobs.queue_limit()}}}});
}

void get_metrics(const RouteContext& c, const Request&, Response& res, const Params&) {
  Metrics::Gauges g;
  g.jobs_by_status = c.store.counts_by_status();
  g.queue_depth = c.jobs.queue_depth();
  g.queue_limit = c.jobs.queue_limit();
  g.running = c.jobs.running();
  g.workers = c.jobs.workers();
  g.workers_alive = c.jobs.workers_alive();
  g.node = c.jobs.node();
  res.set_content(c.metrics.render(g), "text/plain; version=0.0.4");
}

void get_openapi(const RouteContext& c, const Request&, Response& res, const Params&) {
  send_json(res, 200, c.openapi());
}

}  // namespace

std::vector<Route> service_routes(const RouteContext& c) {
  return {
      {.method = "GET",
       .path = "/v1/presets",
       .operation_id = "listPresets",
       .summary = "The paper's simulations A-K as full job specs",
       .responses = {200},
       .handler = bind_handler(c, list_presets)},
      {.method = "GET",
       .path = "/v1/presets/{name}",
       .operation_id = "getPreset",
       .summary = "One preset as a full job spec",
       .responses = {200, 404},
       .handler = bind_handler(c, get_preset)},
      {.method = "GET",
       .path = "/v1/health",
       .operation_id = "getHealth",
       .summary = "Liveness and readiness: database kind and reachable, workers alive, queue depth",
       .responses = {200, 503},
       .handler = bind_handler(c, get_health)},
      {.method = "GET",
       .path = "/metrics",
       .operation_id = "getMetrics",
       .summary = "Prometheus text format: jobs, queue, engine speed, requests",
       .responses = {200},
       .handler = bind_handler(c, get_metrics)},
      {.method = "GET",
       .path = "/v1/openapi.json",
       .operation_id = "getOpenApi",
       .summary = "This OpenAPI 3 document",
       .responses = {200},
       .handler = bind_handler(c, get_openapi)},
  };
}

}  // namespace shearbox::server
