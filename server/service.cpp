#include "server/service.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <charconv>
#include <chrono>
#include <set>

#include "server/documents.hpp"
#include "server/migrations.hpp"
#include "server/text.hpp"

namespace shearbox::server {

using json = nlohmann::json;

namespace {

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

// Whether `path` fits the template, a "{name}" standing for one non-empty segment: the same
// language as route_regex(), without compiling a regex per request.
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

bool equal_constant_time(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d |= static_cast<unsigned char>(a[k] ^ b[k]);
  return d == 0;
}

const char* reason(int status) {
  switch (status) {
    case 400:
      return "Bad request";
    case 408:
      return "Request timeout";
    case 414:
      return "URI too long";
    case 415:
      return "Unsupported media type";
    case 416:
      return "Range not satisfiable";
    case 417:
      return "Expectation failed";
    case 431:
      return "Request header fields too large";
    case 503:
      return "Service unavailable";
    default:
      return "Request failed";
  }
}

constexpr const char* kMethods[] = {"GET", "POST", "PUT", "PATCH", "DELETE"};

}  // namespace

Service::Service(ServiceConfig config) : config_(std::move(config)) {
  store_ = std::make_unique<Store>(config_.db_path, config_.db_readers, config_.busy_timeout_ms);
  const auto [queued, recovered] = store_->recover(now_rfc3339());
  spdlog::info("database path={} schema_version={} queued={} recovered_running={}", config_.db_path,
               store_->schema_version(), queued.size(), recovered);
  jobs_ = std::make_unique<JobManager>(*store_, metrics_, config_.jobs);
  pending_ = queued;
  long_polls_limit_ = std::max(1, config_.http_threads / 2);
  build_routes();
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
    if (!config_.token.empty() && !is_open_path(req.path)) {
      const std::string auth = req.get_header_value("Authorization");
      if (!equal_constant_time(auth, "Bearer " + config_.token)) {
        res.set_header("WWW-Authenticate", "Bearer realm=\"shearbox\"");
        send_problem(res, 401, "/problems/unauthorized", "Authentication required",
                     "send the server's token as 'Authorization: Bearer <token>'");
        return HR::Handled;
      }
    }
    const bool may_have_body = req.method == "POST" || req.method == "PUT" ||
                               req.method == "PATCH" || req.method == "DELETE";
    if (req.has_header("Transfer-Encoding")) {
      // httplib 0.11 reads chunked bodies without any limit: refuse them before they are read.
      res.set_header("Connection", "close");
      send_problem(res, 411, "/problems/length-required", "Length required",
                   "chunked request bodies are not accepted; send the body with a "
                   "Content-Length header");
      return HR::Handled;
    }
    if (!may_have_body) return HR::Unhandled;
    if (!req.has_header("Content-Length")) {
      if (req.method == "POST" && (req.path == "/v1/jobs" || req.path == "/v1/series")) {
        res.set_header("Connection", "close");
        send_problem(res, 411, "/problems/length-required", "Length required",
                     "the job spec must be sent with a Content-Length header");
        return HR::Handled;
      }
      // RFC 9112 §6.3: a request without Content-Length or Transfer-Encoding has an empty body.
      // httplib 0.11 would instead read until the client closes (curl -X DELETE would hang), so
      // say so explicitly. The request object is httplib's own non-const one; only this header
      // is added.
      const_cast<httplib::Request&>(req).set_header("Content-Length", "0");
      return HR::Unhandled;
    }
    const std::string len = req.get_header_value("Content-Length");
    std::size_t n = 0;
    const auto [p, ec] = std::from_chars(len.data(), len.data() + len.size(), n);
    if (ec != std::errc() || p != len.data() + len.size()) {
      res.set_header("Connection", "close");
      send_problem(res, 400, "/problems/bad-request", "Malformed Content-Length",
                   "Content-Length must be a decimal number of bytes");
      return HR::Handled;
    }
    if (n > config_.max_body_bytes) {
      // Refused before reading: the client is told to close, the server drops what follows.
      res.set_header("Connection", "close");
      send_problem(res, 413, "/problems/body-too-large", "Request body too large",
                   "the body has " + std::to_string(n) + " bytes; the limit is " +
                       std::to_string(config_.max_body_bytes) + " bytes");
      return HR::Handled;
    }
    return HR::Unhandled;
  });

  // httplib's own error answers (bad request line, the 8 KiB form-body cap, ...) come with an
  // empty body; give them a problem document. Answers of our handlers already have one.
  svr.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413) {
      send_problem(res, 413, "/problems/body-too-large", "Request body too large",
                   "bodies sent as application/x-www-form-urlencoded (curl -d without a "
                   "Content-Type) are capped at 8 KiB by the HTTP library; send the job spec with "
                   "'Content-Type: application/json' (limit " +
                       std::to_string(config_.max_body_bytes) + " bytes)");
    } else if (res.status == 404) {
      send_problem(res, 404, "/problems/not-found", "Not found",
                   "no resource at " + req.path + "; see /v1/openapi.json");
    } else {
      const int status = res.status;
      send_problem(res, status, "/problems/http-" + std::to_string(status), reason(status),
                   "the request could not be handled");
    }
  });

  svr.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        bool busy = false;
        try {
          std::rethrow_exception(ep);
        } catch (const SqliteError& e) {
          what = e.what();
          busy = (e.code() & 0xff) == 5 || (e.code() & 0xff) == 6;  // SQLITE_BUSY / LOCKED
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::error("request_failed method={} path={} error=\"{}\"", req.method, req.path, what);
        res.headers.clear();
        if (busy) {
          res.set_header("Retry-After", "1");
          send_problem(res, 503, "/problems/busy", "Database busy",
                       "the database was locked for too long; retry shortly");
        } else {
          // The exception text stays in the log: it may name internals.
          send_problem(res, 500, "/problems/internal", "Internal server error",
                       "the server failed to handle this request; the error is in its log");
        }
      });

  svr.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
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
  });

  // Every route of the table through one wrapper: path parameters, timing.
  auto wrap = [](std::function<void(const httplib::Request&, httplib::Response&,
                                    const std::vector<std::string>&)>
                     handler) {
    return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::string> params;
      for (std::size_t k = 1; k < req.matches.size(); ++k) params.push_back(req.matches[k].str());
      handler(req, res, params);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      res.set_header("Server-Timing", "app;dur=" + std::to_string(ms));
    };
  };
  auto add = [&svr](const std::string& method, const std::string& pattern,
                    httplib::Server::Handler h) {
    if (method == "GET") svr.Get(pattern, std::move(h));
    if (method == "POST") svr.Post(pattern, std::move(h));
    if (method == "PUT") svr.Put(pattern, std::move(h));
    if (method == "PATCH") svr.Patch(pattern, std::move(h));
    if (method == "DELETE") svr.Delete(pattern, std::move(h));
  };
  std::map<std::string, std::set<std::string>> allowed;  // path template -> methods
  for (const Route& r : routes_) {
    add(r.method, route_regex(r.path), wrap(r.handler));
    if (allowed[r.path].empty()) route_paths_.push_back(r.path);
    allowed[r.path].insert(r.method);
  }
  // A known path with another method: 405 with Allow (HEAD is GET's, answered by httplib).
  for (const auto& [path, methods] : allowed) {
    std::string allow;
    for (const std::string& m : methods) allow += (allow.empty() ? "" : ", ") + m;
    if (methods.count("GET") != 0) allow += ", HEAD";
    for (const char* m : kMethods) {
      if (methods.count(m) != 0) continue;
      add(m, route_regex(path),
          wrap([allow, m = std::string(m)](const httplib::Request& req, httplib::Response& res,
                                           const std::vector<std::string>&) {
            res.set_header("Allow", allow);
            send_problem(res, 405, "/problems/method-not-allowed", "Method not allowed",
                         m + " is not allowed on " + req.path + "; allowed: " + allow);
          }));
    }
  }
  for (const char* m : kMethods)
    add(m, ".*",
        wrap([](const httplib::Request& req, httplib::Response& res,
                const std::vector<std::string>&) {
          send_problem(res, 404, "/problems/not-found", "Not found",
                       "no resource at " + req.path + "; see /v1/openapi.json");
        }));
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
  jobs_->start(pending_);
  pending_.clear();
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
