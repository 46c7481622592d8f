#include "server/documents.hpp"

#include <httplib.h>

namespace shearbox::server {

using json = nlohmann::json;

void send_problem(httplib::Response& res, const json& p) {
  res.status = p.value("status", 500);
  // Replace, not throw, on invalid UTF-8: a problem may quote the client's own bad bytes (a
  // parse error's "last read", an unknown preset name), and that must stay a 4xx answer.
  res.set_content(p.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                  "application/problem+json");
}

void send_problem(httplib::Response& res, int status, const std::string& type,
                  const std::string& title, const std::string& detail) {
  send_problem(res, problem(status, type, title, detail));
}

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                  "application/json");
}

bool is_terminal(const std::string& s) {
  return s == "succeeded" || s == "failed" || s == "cancelled";
}

namespace {

json or_null(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }
json or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json parse_or_null(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  return json::parse(*text, nullptr, false);
}

}  // namespace

json status_document(const JobRow& row, const std::optional<LiveJob>& live, bool with_request) {
  const std::string self = "/v1/jobs/" + row.id;
  json doc;
  doc["id"] = row.id;
  std::string status = row.status;
  json progress = {{"stage", or_null(row.stage)},
                   {"fraction", or_null(row.fraction)},
                   {"displacement_mm", or_null(row.displacement_mm)},
                   {"eta_s", or_null(row.eta_s)}};
  // The database row is the truth once a job has ended; while it runs the worker's in-memory
  // progress is fresher than the throttled progress row.
  if (live && !is_terminal(row.status)) {
    status = live->status;
    if (!live->stage.empty()) {
      progress = {{"stage", live->stage},
                  {"fraction", live->fraction},
                  {"displacement_mm", live->displacement_mm},
                  {"overall_fraction", live->overall_fraction},
                  {"eta_s", or_null(live->eta_s)}};
    }
    if (live->cancel_requested) doc["cancel_requested"] = true;
  }
  // A cancellation asked for on another node than the one running the job.
  if (row.cancel_requested && !is_terminal(row.status)) doc["cancel_requested"] = true;
  doc["status"] = status;
  doc["attempt"] = row.attempt;
  // The node that holds the job (claimed or running) or that ran it last; null before a claim.
  doc["node"] = or_null(row.lease_node);
  doc["preset"] = or_null(row.preset);
  doc["label"] = row.label;
  doc["progress"] = progress;
  doc["created"] = row.created;
  doc["started"] = or_null(row.started);
  doc["finished"] = or_null(row.finished);
  doc["updated"] = row.updated;
  if (with_request) doc["request"] = json::parse(row.request_json, nullptr, false);
  doc["error"] = parse_or_null(row.error_json);
  doc["summary"] = parse_or_null(row.summary_json);
  doc["series_id"] = or_null(row.series_id);
  json links = {{"self", self}};
  if (row.series_id) links["series"] = "/v1/series/" + *row.series_id;
  if (!is_terminal(row.status)) links["cancel"] = self + "/cancel";
  if (row.status == "succeeded") {
    links["curves"] = self + "/curves";
    links["curves_csv"] = self + "/curves?format=csv";
    links["parameters"] = self + "/parameters";
    links["bands"] = self + "/bands";
    links["fields"] = self + "/fields";
    links["columns"] = self + "/columns";
    links["export_ags4"] = self + "/export?format=ags4";
    links["plots"] = self + "/plots";
  }
  doc["links"] = links;
  return doc;
}

}  // namespace shearbox::server
