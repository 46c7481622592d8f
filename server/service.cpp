#include "server/service.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "server/http_errors.hpp"
#include "server/postgres.hpp"
#include "server/request_guards.hpp"
#include "server/route_dispatch.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

Service::Service(ServiceConfig config)
    : config_(std::move(config)), long_polls_(std::max(1, config_.http_threads / 2)) {
  store_ = open_store(config_.db, config_.db_options);
  // A URL may carry a password: only a file path is logged.
  spdlog::info("database path={} kind={} schema_version={} node={}",
               is_postgresql_url(config_.db) ? "-" : config_.db, store_->kind(),
               store_->schema_version(), config_.jobs.node);
  jobs_ = std::make_unique<JobManager>(*store_, metrics_, config_.jobs);
  routes_ =
      route_table({*store_, *jobs_, config_, metrics_, long_polls_, [this] { return openapi(); }});
  install();
}

Service::~Service() { stop(); }

void Service::install() {
  http_ = std::make_unique<httplib::Server>();
  httplib::Server& svr = *http_;
  const int threads = std::max(2, config_.http_threads);
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  svr.set_payload_max_length(config_.max_body_bytes);
  svr.set_keep_alive_max_count(20);
  svr.set_keep_alive_timeout(5);
  // Headers and body leave in separate writes; with Nagle on, the body waits for the client's
  // delayed ACK (~40 ms on Linux): measured p50 44 ms on the status route before, see
  // docs/BENCHMARKS.md.
  svr.set_tcp_nodelay(true);
  svr.set_read_timeout(10);
  svr.set_write_timeout(10);

  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    using HR = httplib::Server::HandlerResponse;
    if (refuse_unauthorised(config_, is_open_path(req.path), req, res)) return HR::Handled;
    return refuse_body(config_, req, res) ? HR::Handled : HR::Unhandled;
  });
  svr.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    answer_http_error(config_, req, res);
  });
  svr.set_exception_handler(answer_exception);
  svr.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { log_request(req, res); });
  route_paths_ = register_routes(svr, routes_);
}

void Service::log_request(const httplib::Request& req, const httplib::Response& res) {
  const std::string timing = res.get_header_value("Server-Timing");
  double ms = -1.0;
  if (const auto pos = timing.find("dur="); pos != std::string::npos)
    ms = std::strtod(timing.c_str() + pos + 4, nullptr);
  const std::string route = route_label(req.path);
  metrics_.observe_request(req.method, route, res.status, ms < 0.0 ? 0.0 : ms / 1000.0);
  if (ms >= 0.0)
    spdlog::info("request method={} path={} route={} status={} ms={:.2f}", req.method, req.path,
                 route, res.status, ms);
  else
    spdlog::info("request method={} path={} route={} status={} ms=-", req.method, req.path, route,
                 res.status);
}

bool Service::is_open_path(const std::string& path) const {
  if (path.rfind("/v1/", 0) == 0) return false;  // the API always wants the token
  for (const Route& r : routes_)
    if (r.open && matches_template(r.path, path)) return true;
  return false;
}

std::string Service::route_label(const std::string& path) const {
  for (const std::string& t : route_paths_)
    if (matches_template(t, path)) return t;
  return "other";
}

int Service::bind() {
  const int recovered = jobs_->start();
  spdlog::info("queue queued={} recovered_running={}", jobs_->queue_depth(), recovered);
  if (config_.port == 0) {
    port_ = http_->bind_to_any_port(config_.host);
    if (port_ < 0) throw std::runtime_error("cannot listen on " + config_.host + " (any port)");
  } else {
    if (!http_->bind_to_port(config_.host, config_.port))
      throw std::runtime_error("cannot listen on " + config_.host + ":" +
                               std::to_string(config_.port));
    port_ = config_.port;
  }
  spdlog::info("listening host={} port={} workers={} queue_limit={}", config_.host, port_,
               jobs_->workers(), jobs_->queue_limit());
  return port_;
}

void Service::listen() { http_->listen_after_bind(); }

int Service::start_in_background() {
  bind();
  listener_ = std::thread([this] { listen(); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!http_->is_running()) {
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error("the HTTP server did not start");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return port_;
}

void Service::stop() {
  if (stopped_) return;
  stopped_ = true;
  // Workers first: long-polls wake, submissions get 503, running jobs are cancelled (requeue
  // policy) or finished (finish policy) while status requests are still answered.
  jobs_->shutdown();
  if (port_ >= 0) {
    // stop() on a server that is not yet running would leave listen_after_bind() hanging.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (listener_.joinable() && !http_->is_running() &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    http_->stop();
  }
  if (listener_.joinable()) listener_.join();
  spdlog::info("stopped");
}

}  // namespace shearbox::server
