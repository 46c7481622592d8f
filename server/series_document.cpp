#include "server/series_document.hpp"

#include <algorithm>

#include "server/documents.hpp"

namespace shearbox::server {

using json = nlohmann::json;

double normal_stress_of(const JobRow& job) {
  const json request = json::parse(job.request_json, nullptr, false);
  const json::json_pointer p("/test/normal_stress_kPa");
  return request.is_object() && request.contains(p) && request[p].is_number()
             ? request[p].get<double>()
             : 0.0;
}

json fitted_envelope(const SeriesRow& s) {
  if (s.status != "succeeded" || !s.envelope_json) return nullptr;
  json envelope = json::parse(*s.envelope_json, nullptr, false);
  return envelope.is_object() && !envelope.contains("error") ? envelope : json(nullptr);
}

namespace {

// Mean run fraction of the jobs (a succeeded job counts 1, a queued one 0) and the longest eta
// of the running ones; the eta is null while a job waits, since its start is unknown.
json series_progress(const std::vector<JobRow>& jobs, const std::map<std::string, LiveJob>& live) {
  double sum = 0.0, eta = 0.0;
  bool eta_known = true;
  std::map<std::string, int> counts;
  for (const JobRow& j : jobs) {
    const auto it = live.find(j.id);
    const bool is_live = it != live.end() && !is_terminal(j.status);
    const std::string status = is_live ? it->second.status : j.status;
    ++counts[status];
    if (j.status == "succeeded") {
      sum += 1.0;
    } else if (is_live && status == "running") {
      sum += it->second.overall_fraction;
      if (it->second.eta_s)
        eta = std::max(eta, *it->second.eta_s);
      else
        eta_known = false;
    } else if (!is_terminal(j.status)) {
      eta_known = false;
    }
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, jobs.size()));
  return {{"fraction", sum / n},
          {"jobs", jobs.size()},
          {"jobs_queued", counts["queued"]},
          {"jobs_running", counts["running"]},
          {"jobs_succeeded", counts["succeeded"]},
          {"jobs_failed", counts["failed"]},
          {"jobs_cancelled", counts["cancelled"]},
          {"eta_s", eta_known ? json(eta) : json(nullptr)}};
}

// The first failed job's error, with which job it was.
json series_error(const std::vector<JobRow>& jobs) {
  for (const JobRow& j : jobs)
    if (j.status == "failed")
      return {{"job_id", j.id},
              {"normal_stress_kPa", normal_stress_of(j)},
              {"detail", "the job at " + json(normal_stress_of(j)).dump() + " kPa failed"},
              {"problem", json::parse(j.error_json.value_or("null"), nullptr, false)}};
  return nullptr;
}

}  // namespace

json series_document(const SeriesRow& s, const std::vector<JobRow>& jobs,
                     const std::map<std::string, LiveJob>& live, bool with_request) {
  const std::string self = "/v1/series/" + s.id;
  json items = json::array(), stresses = json::array();
  std::string updated = s.created;
  for (const JobRow& j : jobs) {
    const auto it = live.find(j.id);
    json item = status_document(
        j, it == live.end() ? std::nullopt : std::optional<LiveJob>(it->second), false);
    item["normal_stress_kPa"] = normal_stress_of(j);
    stresses.push_back(normal_stress_of(j));
    items.push_back(item);
    updated = std::max(updated, j.updated);
  }
  json doc = {{"id", s.id},
              {"status", s.status},
              {"preset", s.preset ? json(*s.preset) : json(nullptr)},
              {"label", s.label},
              {"normal_stresses_kPa", stresses},
              {"created", s.created},
              {"updated", updated},
              {"progress", series_progress(jobs, live)},
              {"jobs", items},
              {"error", series_error(jobs)}};
  if (with_request) doc["request"] = json::parse(s.request_json, nullptr, false);
  json envelope = nullptr;
  if (s.status == "succeeded" && s.envelope_json)
    envelope = json::parse(*s.envelope_json, nullptr, false);
  doc["envelope"] = envelope;
  json links = {{"self", self}};
  if (!is_terminal(s.status)) links["cancel"] = self + "/cancel";
  if (envelope.is_object() && !envelope.contains("error")) {
    links["envelope"] = self + "/envelope";
    links["envelope_csv"] = self + "/envelope?format=csv";
    links["export_ags4"] = self + "/export?format=ags4";
    links["plots"] = self + "/plots";
    links["envelope_svg"] = self + "/plots/envelope.svg";
  }
  doc["links"] = links;
  return doc;
}

}  // namespace shearbox::server
