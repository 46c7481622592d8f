// AGS4 export routes: a succeeded job, or a succeeded series with its envelope, as
// an AGS4 file (api/ags4.hpp).
#include <httplib.h>

#include <algorithm>

#include "api/ags4.hpp"
#include "server/documents.hpp"
#include "server/route_helpers.hpp"
#include "server/series_document.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

namespace {

// ?format= must be ags4 (the default); writes a 400 otherwise.
bool ags4_format(const Request& req, Response& res) {
  if (!req.has_param("format") || req.get_param_value("format") == "ags4") return true;
  invalid_query(res, "format", "format must be ags4, got '" + req.get_param_value("format") + "'");
  return false;
}

// A succeeded job's row as one specimen of the file.
Ags4Specimen stored_specimen(Store& store, const JobRow& job) {
  Ags4Specimen s{{job.id, normal_stress_of(job),
                  json::parse(store.result(job.id, "parameters").value_or("null"))},
                 {}};
  const json& p = s.member.parameters;
  if (p.is_object() && p.contains("critical_from_mm") && p["critical_from_mm"].is_number())
    s.critical_vertical_displacement_mm =
        vertical_displacement_at(json::parse(store.result(job.id, "curves").value_or("null")),
                                 p["critical_from_mm"].get<double>());
  return s;
}

Ags4Export export_header(const std::string& id, const std::string& label,
                         const std::string& request_json) {
  Ags4Export d;
  d.sample_id = id;
  d.label = label;
  d.date = now_rfc3339().substr(0, 10);
  d.producer = "shearbox " SHEARBOX_VERSION;
  const json request = json::parse(request_json, nullptr, false);
  const json::json_pointer density("/material/density_kg_m3");
  if (request.is_object() && request.contains(density)) d.particle_density_kg_m3 = request[density];
  return d;
}

void send_ags4(Response& res, const std::string& id, const Ags4Export& d) {
  res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".ags\"");
  res.set_content(write_ags4(d), "text/plain; charset=us-ascii");
}

void export_job(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!ags4_format(req, res)) return;
  const std::optional<JobRow> job = succeeded_job(c.store, res, id);
  if (!job) return;
  Ags4Export d = export_header(id, job->label, job->request_json);
  d.specimens.push_back(stored_specimen(c.store, *job));
  send_ags4(res, id, d);
}

void export_series(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!ags4_format(req, res)) return;
  const std::optional<SeriesRow> s = find_series(c.store, res, id);
  if (!s) return;
  const json envelope = s->envelope_json ? json::parse(*s->envelope_json) : json(nullptr);
  if (s->status != "succeeded" || !envelope.is_object() || envelope.contains("error")) {
    json doc = problem(
        409, "/problems/no-envelope", "The series has no envelope yet",
        "series " + id + " is " + s->status + "; it can be exported once every job has succeeded");
    doc["series_status"] = s->status;
    return send_problem(res, doc);
  }
  Ags4Export d = export_header(id, s->label, s->request_json);
  d.envelope = envelope;
  for (const JobRow& job : c.store.series_jobs(id))
    d.specimens.push_back(stored_specimen(c.store, job));
  std::sort(d.specimens.begin(), d.specimens.end(), [](const auto& a, const auto& b) {
    return a.member.normal_stress_kPa < b.member.normal_stress_kPa;
  });
  send_ags4(res, id, d);
}

}  // namespace

std::vector<Route> export_routes(const RouteContext& c) {
  return {
      {.method = "GET",
       .path = "/v1/jobs/{id}/export",
       .operation_id = "exportJob",
       .summary =
           "A succeeded job as an AGS4 file (PROJ, TRAN, LOCA, SAMP, SHBG, SHBT, ABBR, TYPE, UNIT)",
       .query = {{"format", "string", "ags4 (the default)"}},
       .responses = {200, 400, 404, 409},
       .handler = bind_handler(c, export_job)},
      {.method = "GET",
       .path = "/v1/series/{id}/export",
       .operation_id = "exportSeries",
       .summary = "A succeeded series as an AGS4 file: SHBG with the envelope's c' and phi', SHBT "
                  "per specimen",
       .query = {{"format", "string", "ags4 (the default)"}},
       .responses = {200, 400, 404, 409},
       .handler = bind_handler(c, export_series)},
  };
}

}  // namespace shearbox::server
