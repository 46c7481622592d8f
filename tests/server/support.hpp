// Helpers of the server tests: a temporary folder, the real service on an ephemeral loopback
// port with a real SQLite file, a scripted stand-in engine for the queue and error tests, and
// polling with a deadline (never a fixed sleep).
#pragma once

#include <arpa/inet.h>
#include <doctest/doctest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "server/service.hpp"
#include "support/small_preset_d.hpp"
#include "support/temp_dir.hpp"

namespace shearbox::test {

using json = nlohmann::json;

// The small preset-D job as a request body.
inline const std::string kTinySpec = small_preset_d().dump();

// Waits for `done` up to `timeout`, looking every few milliseconds. Returns whether it happened.
inline bool eventually(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// A stand-in engine whose runs go through the stages and then wait until released (or
// cancelled), so a test controls exactly when workers are busy. Its output carries every
// section, so the result routes can be checked without the analysis.
class ScriptedEngine {
 public:
  std::atomic<bool> release{false};
  std::atomic<int> started{0};
  std::atomic<int> cancelled{0};

  server::JobRunner runner() {
    return [this](const JobSpec& spec, const RunControl& control, int) -> std::optional<JobOutput> {
      ++started;
      control.on_progress({Stage::generating, 0.0, 0, 0.0});
      control.on_progress({Stage::generating, 1.0, 10, 0.0});
      control.on_progress({Stage::consolidating, 0.5, 20, 0.0});
      control.on_progress({Stage::shearing, 0.25, 30, 0.0});
      while (!release.load()) {
        if (control.cancelled()) {
          ++cancelled;
          return std::nullopt;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      control.on_progress({Stage::shearing, 1.0, 40, 0.0});
      control.on_progress({Stage::analysing, 0.0, 40, 0.0});
      control.on_progress({Stage::analysing, 1.0, 40, 0.0});
      return output(spec);
    };
  }

  static JobOutput output(const JobSpec& spec) {
    JobOutput o;
    o.parameters = {{"peak_phi_ds_deg", 30.5},
                    {"peak_displacement_mm", 0.2},
                    {"peak_shear_stress_kPa", 58.9},
                    {"critical_phi_ds_deg", 24.5},
                    {"critical_from_mm", 0.1},
                    {"critical_state_reached", false},
                    {"critical_source", "end_of_test"},
                    {"peak_psi_deg", 8.0},
                    {"particle_count", 500},
                    {"steps", 1000},
                    {"wall_time_s", 0.01}};
    o.parameter_units = {{"peak_phi_ds_deg", "deg"},
                         {"peak_displacement_mm", "mm"},
                         {"peak_shear_stress_kPa", "kPa"},
                         {"critical_phi_ds_deg", "deg"},
                         {"critical_from_mm", "mm"},
                         {"critical_state_reached", ""},
                         {"critical_source", ""},
                         {"peak_psi_deg", "deg"},
                         {"particle_count", ""},
                         {"steps", ""},
                         {"wall_time_s", "s"}};
    o.curves = {
        {"columns",
         {{"displacement_mm", {0.0, 0.1, 0.2}},
          {"stress_ratio", {0.0, 0.4, 0.6}},
          {"shear_stress_kPa", {0.0, 40.0, 60.0}}}},
        {"units", {{"displacement_mm", "mm"}, {"stress_ratio", ""}, {"shear_stress_kPa", "kPa"}}}};
    o.curves_csv = "displacement_mm,stress_ratio,shear_stress_kPa\n0,0,0\n0.1,0.4,40\n0.2,0.6,60\n";
    if (spec.analysis.bands) o.bands = {{"theta_C_deg", 30.0}, {"theta_R_deg", 15.0}};
    o.fields = json::array({{{"displacement_mm", 0.1}, {"e12", {0.01, 0.02}}},
                            {{"displacement_mm", 0.2}, {"e12", {0.02, 0.04}}}});
    o.columns = json::array({{{"displacement_mm", 0.2}, {"profiles", json::array()}}});
    return o;
  }
};

// The service on 127.0.0.1, any free port, with its database in `db`.
class TestServer {
 public:
  explicit TestServer(const std::string& db, server::ServiceConfig cfg = {}) {
    spdlog::set_level(spdlog::level::warn);
    cfg.host = "127.0.0.1";
    cfg.port = 0;
    cfg.db = db;
    cfg.jobs.progress_interval_s = 0.05;
    service_ = std::make_unique<server::Service>(std::move(cfg));
    port_ = service_->start_in_background();
  }
  ~TestServer() { stop(); }
  void stop() {
    if (service_) service_->stop();
    service_.reset();
  }
  server::Service& service() { return *service_; }
  int port() const { return port_; }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(90, 0);
    return c;
  }

 private:
  std::unique_ptr<server::Service> service_;
  int port_ = -1;
};

inline server::ServiceConfig scripted(ScriptedEngine& engine, int workers = 1,
                                      std::size_t queue_limit = 64) {
  server::ServiceConfig cfg;
  cfg.jobs.workers = workers;
  cfg.jobs.cores = workers;  // each scripted job takes one core: no dependence on the machine
  cfg.jobs.queue_limit = queue_limit;
  cfg.jobs.runner = engine.runner();
  return cfg;
}

// Sends `request` as it is on a new loopback connection and returns everything the server sends
// back until it closes the connection or 10 s pass (for requests httplib's client cannot make).
inline std::string raw_request(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  REQUIRE(::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size()));
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    // One response is enough: stop at the end of its body.
    const auto head_end = out.find("\r\n\r\n");
    const auto cl = out.find("Content-Length: ");
    if (head_end != std::string::npos && cl != std::string::npos && cl < head_end) {
      const std::size_t len = std::stoul(out.substr(cl + 16));
      if (out.size() >= head_end + 4 + len) break;
    }
  }
  ::close(fd);
  return out;
}

inline json body_of(const httplib::Result& r) {
  REQUIRE(r);
  return json::parse(r->body);
}

inline std::string submit(httplib::Client& c, const std::string& body = kTinySpec) {
  const auto r = c.Post("/v1/jobs", body, "application/json");
  REQUIRE(r);
  REQUIRE_MESSAGE(r->status == 201, r->body);
  return json::parse(r->body)["id"].get<std::string>();
}

inline json status(httplib::Client& c, const std::string& id) {
  const auto r = c.Get("/v1/jobs/" + id);
  REQUIRE(r);
  REQUIRE(r->status == 200);
  return json::parse(r->body);
}

inline bool is_terminal_status(const std::string& s) {
  return s == "succeeded" || s == "failed" || s == "cancelled";
}

inline bool has_status(httplib::Client& c, const std::string& id, const std::string& s) {
  return status(c, id)["status"] == s;
}

}  // namespace shearbox::test
