#include "server/metrics.hpp"

#include <sstream>

namespace shearbox::server {

void Metrics::observe_request(const std::string& method, const std::string& route, int status,
                              double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{method, route, status}];
  Latency& l = latency_[route];
  for (std::size_t k = 0; k < kBuckets.size(); ++k)
    if (seconds <= kBuckets[k]) ++l.buckets[k];
  ++l.count;
  l.sum += seconds;
}

void Metrics::observe_run(const std::string& outcome, double particle_steps, double wall_s) {
  std::lock_guard lock(mutex_);
  ++runs_[outcome];
  particle_steps_total_ += particle_steps;
  engine_seconds_total_ += wall_s;
  if (wall_s > 0.0 && particle_steps > 0.0) last_particle_steps_per_s_ = particle_steps / wall_s;
}

std::string Metrics::render(const Gauges& g) const {
  std::ostringstream o;
  o << "# HELP shearbox_jobs Jobs in the database by status.\n# TYPE shearbox_jobs gauge\n";
  for (const char* s : {"queued", "running", "succeeded", "failed", "cancelled"}) {
    const auto it = g.jobs_by_status.find(s);
    o << "shearbox_jobs{status=\"" << s << "\"} " << (it == g.jobs_by_status.end() ? 0 : it->second)
      << "\n";
  }
  o << "# HELP shearbox_node_info The node that answered, by name (every gauge below but the "
       "database's counts is this node's).\n# TYPE shearbox_node_info gauge\n"
    << "shearbox_node_info{node=\"" << g.node << "\"} 1\n";
  o << "# HELP shearbox_queue_depth Jobs waiting for a worker, on every node.\n# TYPE "
       "shearbox_queue_depth gauge\n"
    << "shearbox_queue_depth " << g.queue_depth << "\n"
    << "# HELP shearbox_queue_limit Most jobs that may wait.\n# TYPE shearbox_queue_limit gauge\n"
    << "shearbox_queue_limit " << g.queue_limit << "\n"
    << "# HELP shearbox_running_jobs Jobs this node's workers are running.\n"
    << "# TYPE shearbox_running_jobs gauge\nshearbox_running_jobs " << g.running << "\n"
    << "# HELP shearbox_workers Worker threads configured.\n# TYPE shearbox_workers gauge\n"
    << "shearbox_workers " << g.workers << "\n"
    << "# HELP shearbox_workers_alive Worker threads alive.\n# TYPE shearbox_workers_alive gauge\n"
    << "shearbox_workers_alive " << g.workers_alive << "\n";
  std::lock_guard lock(mutex_);
  o << "# HELP shearbox_engine_runs_total Engine runs finished, by outcome.\n"
    << "# TYPE shearbox_engine_runs_total counter\n";
  for (const auto& [outcome, n] : runs_)
    o << "shearbox_engine_runs_total{outcome=\"" << outcome << "\"} " << n << "\n";
  o << "# HELP shearbox_engine_particle_steps_total Particle-steps simulated.\n"
    << "# TYPE shearbox_engine_particle_steps_total counter\n"
    << "shearbox_engine_particle_steps_total " << particle_steps_total_ << "\n"
    << "# HELP shearbox_engine_seconds_total Wall time of finished engine runs.\n"
    << "# TYPE shearbox_engine_seconds_total counter\n"
    << "shearbox_engine_seconds_total " << engine_seconds_total_ << "\n"
    << "# HELP shearbox_engine_particle_steps_per_second Speed of the last finished run.\n"
    << "# TYPE shearbox_engine_particle_steps_per_second gauge\n"
    << "shearbox_engine_particle_steps_per_second " << last_particle_steps_per_s_ << "\n";
  o << "# HELP shearbox_http_requests_total HTTP requests by method, route and status.\n"
    << "# TYPE shearbox_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    const auto& [method, route, status] = key;
    o << "shearbox_http_requests_total{method=\"" << method << "\",route=\"" << route
      << "\",status=\"" << status << "\"} " << n << "\n";
  }
  o << "# HELP shearbox_http_request_duration_seconds Time to handle a request, by route.\n"
    << "# TYPE shearbox_http_request_duration_seconds histogram\n";
  for (const auto& [route, l] : latency_) {
    for (std::size_t k = 0; k < kBuckets.size(); ++k)
      o << "shearbox_http_request_duration_seconds_bucket{route=\"" << route << "\",le=\""
        << kBuckets[k] << "\"} " << l.buckets[k] << "\n";
    o << "shearbox_http_request_duration_seconds_bucket{route=\"" << route << "\",le=\"+Inf\"} "
      << l.count << "\n"
      << "shearbox_http_request_duration_seconds_sum{route=\"" << route << "\"} " << l.sum << "\n"
      << "shearbox_http_request_duration_seconds_count{route=\"" << route << "\"} " << l.count
      << "\n";
  }
  return o.str();
}

}  // namespace shearbox::server
