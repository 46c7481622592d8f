#include "server/http_errors.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include "server/documents.hpp"
#include "server/postgres.hpp"
#include "server/route_dispatch.hpp"
#include "server/service.hpp"
#include "server/sqlite.hpp"

namespace shearbox::server {

namespace {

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

}  // namespace

void answer_http_error(const ServiceConfig& config, const httplib::Request& req,
                       httplib::Response& res) {
  if (!res.body.empty()) return;  // answers of the routes already have one
  if (res.status == 413) {
    send_problem(res, 413, "/problems/body-too-large", "Request body too large",
                 "bodies sent as application/x-www-form-urlencoded (curl -d without a "
                 "Content-Type) are capped at 8 KiB by the HTTP library; send the job spec with "
                 "'Content-Type: application/json' (limit " +
                     std::to_string(config.max_body_bytes) + " bytes)");
  } else if (res.status == 404) {
    send_no_resource(res, req.path);
  } else {
    const int status = res.status;
    send_problem(res, status, "/problems/http-" + std::to_string(status), reason(status),
                 "the request could not be handled");
  }
}

void answer_exception(const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
  std::string what = "unknown exception";
  bool busy = false;
  try {
    std::rethrow_exception(ep);
  } catch (const SqliteError& e) {
    what = e.what();
    busy = (e.code() & 0xff) == 5 || (e.code() & 0xff) == 6;  // SQLITE_BUSY / LOCKED
  } catch (const PgError& e) {
    what = e.what();
    busy = e.transient();
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  spdlog::error("request_failed method={} path={} error=\"{}\"", req.method, req.path, what);
  res.headers.clear();
  if (busy) {
    res.set_header("Retry-After", "1");
    send_problem(res, 503, "/problems/busy", "Database busy",
                 "the database was locked for too long or could not be reached; retry shortly");
  } else {
    // The exception text stays in the log: it may name internals.
    send_problem(res, 500, "/problems/internal", "Internal server error",
                 "the server failed to handle this request; the error is in its log");
  }
}

}  // namespace shearbox::server
