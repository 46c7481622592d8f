// A succeeded job's results: the curves (JSON columns or CSV), the derived parameters, the shear
// bands, the strain-field snapshots and the marked columns, each from its stored section.
#include <httplib.h>

#include <charconv>
#include <sstream>

#include "server/documents.hpp"
#include "server/route_helpers.hpp"

namespace shearbox::server {

namespace {

// A stored result section, or a 404 "not computed" when the analysis did not produce it.
std::optional<std::string> result_section(Store& store, Response& res, const std::string& id,
                                          const std::string& name) {
  if (!succeeded_job(store, res, id)) return std::nullopt;
  std::optional<std::string> content = store.result(id, name);
  if (!content)
    send_problem(res, 404, "/problems/not-computed", "Not computed",
                 "job " + id + " has no " + name +
                     ": that analysis was switched off in the spec or is not available in this "
                     "version");
  return content;
}

// The column names of the curves in their CSV order (the stored CSV's header row).
std::vector<std::string> csv_header(const std::string& csv) {
  std::vector<std::string> names;
  std::istringstream in(csv.substr(0, csv.find('\n')));
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  return names;
}

// The columns ?columns= keeps, in its order (all of them, in the CSV's order, without it);
// writes a 400 problem and returns nothing for an unknown name or an empty list.
std::optional<std::vector<std::string>> selected_columns(const Request& req, Response& res,
                                                         const json& curves,
                                                         const std::vector<std::string>& all) {
  if (!req.has_param("columns")) return all;
  std::vector<std::string> names;
  std::istringstream in(req.get_param_value("columns"));
  for (std::string n; std::getline(in, n, ',');) {
    if (n.empty()) continue;
    if (!curves["columns"].contains(n)) {
      std::string allowed;
      for (const std::string& a : all) allowed += (allowed.empty() ? "" : ", ") + a;
      invalid_query(res, "columns", "unknown column '" + n + "'; allowed: " + allowed);
      return std::nullopt;
    }
    names.push_back(n);
  }
  if (names.empty()) {
    invalid_query(res, "columns", "name at least one column");
    return std::nullopt;
  }
  return names;
}

// The named columns of the curves document as CSV, in the stored CSV's number format.
std::string columns_csv(const json& curves, const std::vector<std::string>& names) {
  std::ostringstream out;
  out.precision(10);
  for (std::size_t k = 0; k < names.size(); ++k) out << (k ? "," : "") << names[k];
  out << "\n";
  const std::size_t rows = curves["columns"][names[0]].size();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      const json& v = curves["columns"][names[k]][r];
      out << (k ? "," : "");
      if (v.is_number()) out << v.get<double>();
    }
    out << "\n";
  }
  return out.str();
}

void get_curves(const RouteContext& c, const Request& req, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  if (!succeeded_job(c.store, res, id)) return;
  const std::optional<std::string> csv = c.store.result(id, "curves_csv");
  const std::optional<std::string> curves = c.store.result(id, "curves");
  if (!csv || !curves)
    return send_problem(res, 404, "/problems/not-computed", "Not computed",
                        "job " + id + " has no curves");
  const json doc = json::parse(*curves);
  const std::vector<std::string> all = csv_header(*csv);
  const std::optional<std::vector<std::string>> names = selected_columns(req, res, doc, all);
  if (!names || !json_or_csv_format(req, res)) return;
  if (wants_csv(req))
    return send_csv(res, id + "-curves.csv", *names == all ? *csv : columns_csv(doc, *names));
  json columns = json::object(), units = json::object();
  for (const std::string& n : *names) {
    columns[n] = doc["columns"][n];
    units[n] = doc["units"].value(n, "");
  }
  send_json(res, 200, {{"job_id", id}, {"order", *names}, {"columns", columns}, {"units", units}});
}

void get_parameters(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<std::string> text = result_section(c.store, res, id, "parameters");
  if (!text) return;
  const json params = json::parse(*text);
  const json units =
      json::parse(c.store.result(id, "parameter_units").value_or("{}"), nullptr, false);
  json out = json::object();
  for (const auto& [name, value] : params.items()) {
    json entry = {{"value", value}, {"unit", units.is_object() ? units.value(name, "") : ""}};
    // Where a value was taken at a point of the test, say where (MODEL.md §6); the critical
    // values are means over a window, given by where it began.
    const bool peak = name.rfind("peak_", 0) == 0 && name != "peak_displacement_mm" &&
                      name != "peak_vertical_displacement_mm";
    const bool critical = name.rfind("critical_", 0) == 0 && name != "critical_from_mm" &&
                          name != "critical_state_reached" && name != "critical_source";
    if (peak && params.contains("peak_displacement_mm"))
      entry["displacement_mm"] = params["peak_displacement_mm"];
    if (critical && params.contains("critical_from_mm"))
      entry["from_displacement_mm"] = params["critical_from_mm"];
    out[name] = entry;
  }
  send_json(res, 200, {{"job_id", id}, {"parameters", out}});
}

void get_bands(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::optional<std::string> text = result_section(c.store, res, p.at(0), "bands");
  if (!text) return;
  send_json(res, 200, {{"job_id", p.at(0)}, {"bands", json::parse(*text)}});
}

void list_fields(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<std::string> text = result_section(c.store, res, id, "fields");
  if (!text) return;
  const json fields = json::parse(*text);
  json list = json::array();
  for (std::size_t k = 0; k < fields.size(); ++k)
    list.push_back({{"k", k},
                    {"displacement_mm", fields[k].value("displacement_mm", json(nullptr))},
                    {"link", "/v1/jobs/" + id + "/fields/" + std::to_string(k)}});
  send_json(res, 200, {{"job_id", id}, {"snapshots", list}});
}

void get_field(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<std::string> text = result_section(c.store, res, id, "fields");
  if (!text) return;
  const json fields = json::parse(*text);
  std::size_t k = 0;
  const std::string& ks = p.at(1);
  const auto [end, ec] = std::from_chars(ks.data(), ks.data() + ks.size(), k);
  if (ec != std::errc() || end != ks.data() + ks.size() || k >= fields.size())
    return send_problem(res, 404, "/problems/no-snapshot", "No such snapshot",
                        "snapshot k must be an index from 0 to " + std::to_string(fields.size()) +
                            " (exclusive), got '" + ks + "'; GET /v1/jobs/" + id +
                            "/fields lists them");
  json doc = fields[k];
  doc["job_id"] = id;
  doc["k"] = k;
  send_json(res, 200, doc);
}

void get_columns(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::optional<std::string> text = result_section(c.store, res, p.at(0), "columns");
  if (!text) return;
  send_json(res, 200, {{"job_id", p.at(0)}, {"snapshots", json::parse(*text)}});
}

}  // namespace

std::vector<Route> result_routes(const RouteContext& c) {
  return {
      {.method = "GET",
       .path = "/v1/jobs/{id}/curves",
       .operation_id = "getCurves",
       .summary =
           "Recorded curves as JSON columns with units, or CSV (Accept: text/csv or ?format=csv)",
       .query = {{"format", "string", "json (default) or csv"},
                 {"columns", "string", "comma-separated column names to keep"}},
       .responses = {200, 400, 404, 409},
       .handler = bind_handler(c, get_curves)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/parameters",
       .operation_id = "getParameters",
       .summary = "Derived strength and dilatancy parameters, each with unit (and displacement)",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, get_parameters)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/bands",
       .operation_id = "getBands",
       .summary = "Shear band orientations: theta_C and theta_R at peak, bands per snapshot",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, get_bands)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/fields",
       .operation_id = "listFields",
       .summary = "Strain-field snapshots: index k and displacement of each",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, list_fields)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/fields/{k}",
       .operation_id = "getField",
       .summary =
           "One strain-field snapshot (grid geometry, e12, volumetric, deviatoric) by index k",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, get_field)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/columns",
       .operation_id = "getColumns",
       .summary = "Displacement profiles of the marked particle columns per snapshot",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, get_columns)},
  };
}

}  // namespace shearbox::server
