#include "server/request_guards.hpp"

#include <httplib.h>

#include <charconv>

#include "server/documents.hpp"
#include "server/service.hpp"

namespace shearbox::server {

namespace {

bool equal_constant_time(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d |= static_cast<unsigned char>(a[k] ^ b[k]);
  return d == 0;
}

// A refusal after which the client is told to close: the server drops what it sends next.
void refuse_and_close(httplib::Response& res, int status, const std::string& type,
                      const std::string& title, const std::string& detail) {
  res.set_header("Connection", "close");
  send_problem(res, status, type, title, detail);
}

}  // namespace

bool refuse_unauthorised(const ServiceConfig& config, bool open_path, const httplib::Request& req,
                         httplib::Response& res) {
  if (config.token.empty() || open_path) return false;
  const std::string auth = req.get_header_value("Authorization");
  if (equal_constant_time(auth, "Bearer " + config.token)) return false;
  res.set_header("WWW-Authenticate", "Bearer realm=\"shearbox\"");
  send_problem(res, 401, "/problems/unauthorized", "Authentication required",
               "send the server's token as 'Authorization: Bearer <token>'");
  return true;
}

bool refuse_body(const ServiceConfig& config, const httplib::Request& req, httplib::Response& res) {
  const bool may_have_body = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                             req.method == "DELETE";
  if (req.has_header("Transfer-Encoding")) {
    // httplib 0.11 reads chunked bodies without any limit: refuse them before they are read.
    refuse_and_close(res, 411, "/problems/length-required", "Length required",
                     "chunked request bodies are not accepted; send the body with a "
                     "Content-Length header");
    return true;
  }
  if (!may_have_body) return false;
  if (!req.has_header("Content-Length")) {
    if (req.method == "POST" && (req.path == "/v1/jobs" || req.path == "/v1/series")) {
      refuse_and_close(res, 411, "/problems/length-required", "Length required",
                       "the job spec must be sent with a Content-Length header");
      return true;
    }
    // RFC 9112 §6.3: a request without Content-Length or Transfer-Encoding has an empty body.
    // httplib 0.11 would instead read until the client closes (curl -X DELETE would hang), so
    // say so explicitly. The request object is httplib's own non-const one; only this header
    // is added.
    const_cast<httplib::Request&>(req).set_header("Content-Length", "0");
    return false;
  }
  const std::string len = req.get_header_value("Content-Length");
  std::size_t n = 0;
  const auto [p, ec] = std::from_chars(len.data(), len.data() + len.size(), n);
  if (ec != std::errc() || p != len.data() + len.size()) {
    refuse_and_close(res, 400, "/problems/bad-request", "Malformed Content-Length",
                     "Content-Length must be a decimal number of bytes");
    return true;
  }
  if (n > config.max_body_bytes) {
    // Refused before reading.
    refuse_and_close(res, 413, "/problems/body-too-large", "Request body too large",
                     "the body has " + std::to_string(n) + " bytes; the limit is " +
                         std::to_string(config.max_body_bytes) + " bytes");
    return true;
  }
  return false;
}

}  // namespace shearbox::server
