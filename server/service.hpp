// `shearbox serve`: the HTTP service (docs/SERVICE.md) on cpp-httplib, over the job store
// (SQLite or PostgreSQL, store.hpp) and the job manager (queue + workers), answering the route
// table (route_table.hpp).
#pragma once

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/httplib_fwd.hpp"
#include "server/job_manager.hpp"
#include "server/metrics.hpp"
#include "server/route_table.hpp"
#include "server/store.hpp"

namespace shearbox::server {

// Limits and settings of the service; docs/SERVICE.md says why each default is where it is.
struct ServiceConfig {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (tests)
  // A SQLite file path, or a postgresql:// URL (open_store, store.hpp).
  std::string db = "shearbox.db";
  ManagerConfig jobs;
  std::string token;      // non-empty: "Authorization: Bearer <token>" on every request
  int http_threads = 16;  // httplib pool; each keep-alive connection holds one
  std::size_t max_body_bytes = 64 * 1024;
  int max_wait_s = 60;    // ceiling of ?wait_s
  int retry_after_s = 5;  // Retry-After of a 429
  StoreOptions db_options;
};

class Service {
 public:
  // Opens and migrates the database and recovers interrupted jobs (nothing listens yet).
  explicit Service(ServiceConfig config);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds the listening socket and starts the workers; returns the bound port. Throws on failure.
  int bind();
  // Serves until stop(); call after bind(), typically on its own thread.
  void listen();
  // bind() + listen() on a background thread, returning once the server is running (tests).
  int start_in_background();
  // Stops accepting requests, applies the shutdown policy to running jobs, joins the workers and
  // the background thread. The database closes when the Service is destroyed. Idempotent.
  void stop();

  const std::vector<Route>& routes() const { return routes_; }
  nlohmann::json openapi() const;
  int port() const { return port_; }

 private:
  void install();
  void log_request(const httplib::Request& req, const httplib::Response& res);
  std::string route_label(const std::string& path) const;
  bool is_open_path(const std::string& path) const;  // a route served without the token

  ServiceConfig config_;
  Metrics metrics_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<JobManager> jobs_;
  std::unique_ptr<httplib::Server> http_;
  std::vector<Route> routes_;
  std::vector<std::string> route_paths_;  // distinct path templates, for log and metric labels
  std::thread listener_;
  int port_ = -1;
  bool stopped_ = false;
  LongPolls long_polls_;
};

}  // namespace shearbox::server
