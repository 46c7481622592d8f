// Counters for GET /metrics (Prometheus text format 0.0.4). Request counts and latency
// histograms are labelled by route template (bounded cardinality), never by raw path.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace shearbox::server {

class Metrics {
 public:
  void observe_request(const std::string& method, const std::string& route, int status,
                       double seconds);
  // A finished engine run: its outcome and the work it did.
  void observe_run(const std::string& outcome, double particle_steps, double wall_s);

  struct Gauges {
    std::map<std::string, std::int64_t> jobs_by_status;
    std::size_t queue_depth = 0, queue_limit = 0;
    int running = 0, workers = 0, workers_alive = 0;
    std::string node;  // this node's name (ManagerConfig::node)
  };
  std::string render(const Gauges& g) const;

 private:
  static constexpr std::array<double, 10> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025,
                                                      0.05,  0.1,    0.25,  1.0,  10.0};
  struct Latency {
    std::array<std::uint64_t, kBuckets.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::string, Latency> latency_;  // by route
  std::map<std::string, std::uint64_t> runs_;
  double particle_steps_total_ = 0.0, engine_seconds_total_ = 0.0;
  double last_particle_steps_per_s_ = 0.0;
};

}  // namespace shearbox::server
