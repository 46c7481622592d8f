// The OpenAPI 3 document, generated from the route table (paths, methods, parameters,
// responses) and the job spec's field table (request schema with units and ranges), so it can
// only list what is served.
#include <map>

#include "api/job_spec.hpp"
#include "api/series_spec.hpp"
#include "api/spec_fields.hpp"
#include "server/service.hpp"

namespace shearbox::server {

using json = nlohmann::json;

namespace {

const char* status_text(int code) {
  switch (code) {
    case 200:
      return "OK";
    case 201:
      return "Created: the job is stored and queued";
    case 202:
      return "Accepted: cancellation done or under way";
    case 204:
      return "Deleted";
    case 304:
      return "Not modified (If-None-Match matched the ETag)";
    case 400:
      return "Malformed request (JSON or query parameter)";
    case 404:
      return "No such job, resource or section (not computed)";
    case 409:
      return "Conflict with the job's state or a reused Idempotency-Key";
    case 411:
      return "Length required (chunked or length-less body)";
    case 413:
      return "Body too large";
    case 422:
      return "Invalid job spec: errors[] with JSON pointers";
    case 429:
      return "Queue full; see Retry-After";
    case 503:
      return "Unavailable (shutting down, database busy, workers down)";
    default:
      return "Response";
  }
}

// One field's schema, from its row of the spec table: type, range, unit and meaning.
json field_schema(const SpecField& f) {
  const std::string unit = f.unit.symbol;
  const std::string described = f.description + (unit.empty() ? "" : " (unit: " + unit + ")");
  switch (f.kind) {
    case FieldKind::preset:
      return {{"type", "string"}, {"enum", preset_names()}, {"description", described}};
    case FieldKind::text:
      return {{"type", "string"},
              {"maxLength", static_cast<std::size_t>(f.max)},
              {"description", described}};
    case FieldKind::number:
    case FieldKind::integer:
    case FieldKind::nullable: {
      json s = {{"type", f.kind == FieldKind::integer ? "integer" : "number"},
                {"minimum", f.min},
                {"maximum", f.max},
                {"description", described},
                {"x-unit", unit}};
      if (f.kind == FieldKind::nullable) s["nullable"] = true;
      return s;
    }
    case FieldKind::boolean:
      return {{"type", "boolean"}, {"description", described}};
    case FieldKind::displacements:
      return {{"type", "array"},
              {"maxItems", f.max_items},
              {"items", {{"type", "number"}, {"minimum", f.min}, {"x-unit", unit}}},
              {"description", described}};
  }
  return json::object();
}

// The request schema: every field of the spec table, the groups as nested objects.
json job_spec_schema() {
  json props = json::object();
  std::map<std::string, json> groups;
  for (const SpecField& f : spec_fields()) {
    const std::string ptr = f.pointer;  // "/group/name" or "/name"
    const auto slash = ptr.find('/', 1);
    if (slash == std::string::npos)
      props[ptr.substr(1)] = field_schema(f);
    else
      groups[ptr.substr(1, slash - 1)]["properties"][ptr.substr(slash + 1)] = field_schema(f);
  }
  for (auto& [name, g] : groups) {
    g["type"] = "object";
    g["additionalProperties"] = false;
    props[name] = g;
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"description",
           "A preset fills every field; given fields override it; unknown fields are rejected"},
          {"properties", props}};
}

// A series: the job spec's fields without test.normal_stress_kPa, and the stresses.
json series_spec_schema() {
  json schema = job_spec_schema();
  schema["properties"]["test"]["properties"].erase("normal_stress_kPa");
  schema["properties"]["normal_stresses_kPa"] = {
      {"type", "array"},
      {"minItems", kMinSeriesStresses},
      {"maxItems", kMaxSeriesStresses},
      {"uniqueItems", true},
      {"items", {{"type", "number"}, {"x-unit", "kPa"}}},
      {"description",
       "the normal stresses of the specimens, each in test.normal_stress_kPa's "
       "range; one job per stress (unit: kPa)"}};
  schema["required"] = json::array({"normal_stresses_kPa"});
  schema["description"] =
      "A test series: a job spec (preset and/or fields, without test.normal_stress_kPa) and "
      "the normal stresses; the label names the series and its jobs";
  return schema;
}

json problem_schema() {
  const json str = {{"type", "string"}};
  json error_item = {{"type", "object"}};
  error_item["properties"] = {{"pointer", str}, {"parameter", str}, {"detail", str}};
  json props = {{"type", str}, {"title", str}, {"status", {{"type", "integer"}}}, {"detail", str}};
  props["errors"] = {{"type", "array"}, {"items", error_item}};
  return {{"type", "object"}, {"description", "RFC 9457 problem details"}, {"properties", props}};
}

}  // namespace

json Service::openapi() const {
  json paths = json::object();
  for (const Route& r : routes_) {
    json op = {{"operationId", r.operation_id}, {"summary", r.summary}};
    json params = json::array();
    for (std::size_t k = r.path.find('{'); k != std::string::npos; k = r.path.find('{', k + 1)) {
      const std::string name = r.path.substr(k + 1, r.path.find('}', k) - k - 1);
      params.push_back({{"name", name},
                        {"in", "path"},
                        {"required", true},
                        {"schema", {{"type", name == "k" ? "integer" : "string"}}}});
    }
    for (const QueryParam& q : r.query)
      params.push_back({{"name", q.name},
                        {"in", "query"},
                        {"required", false},
                        {"description", q.description},
                        {"schema", {{"type", q.type}}}});
    if (r.json_body)
      params.push_back({{"name", "Idempotency-Key"},
                        {"in", "header"},
                        {"required", false},
                        {"schema", {{"type", "string"}, {"maxLength", 255}}}});
    if (!params.empty()) op["parameters"] = params;
    if (r.json_body)
      op["requestBody"] = {{"required", true},
                           {"content",
                            {{"application/json",
                              {{"schema", {{"$ref", "#/components/schemas/" + r.body_schema}}}}}}}};
    json responses = json::object();
    for (const int code : r.responses) {
      json resp = {{"description", status_text(code)}};
      if (code >= 400)
        resp["content"] = {
            {"application/problem+json", {{"schema", {{"$ref", "#/components/schemas/Problem"}}}}}};
      else if (code != 204 && code != 304)
        resp["content"] = {{r.path == "/metrics" ? "text/plain" : r.content_type, json::object()}};
      if ((r.operation_id == "getCurves" || r.operation_id == "getEnvelope") && code == 200)
        resp["content"]["text/csv"] = json::object();
      if ((r.operation_id == "exportJob" || r.operation_id == "exportSeries") && code == 200)
        resp["content"] = {
            {"text/plain", {{"schema", {{"type", "string"}, {"description", "an AGS4 file"}}}}}};
      if (code == 429) resp["headers"] = {{"Retry-After", {{"schema", {{"type", "integer"}}}}}};
      responses[std::to_string(code)] = resp;
    }
    op["responses"] = responses;
    std::string method = r.method;
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (r.open) op["security"] = json::array();  // no token: the page shells hold no data
    paths[r.path][method] = op;
  }
  json doc = {
      {"openapi", "3.0.3"},
      {"info",
       {{"title", "shearbox"},
        {"version", SHEARBOX_VERSION},
        {"description",
         "2D DEM simulation of the direct shear test as a job service: submit a job spec, follow "
         "its status, fetch curves, parameters and plots; or submit a test series and fetch its "
         "failure envelope, its plot and the AGS4 export. This document is the contract, route "
         "by route; docs/SERVICE.md explains it."}}},
      {"paths", paths},
      {"components",
       {{"schemas",
         {{"JobSpec", job_spec_schema()},
          {"SeriesSpec", series_spec_schema()},
          {"Problem", problem_schema()}}}}}};
  if (!config_.token.empty()) {
    doc["components"]["securitySchemes"] = {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}};
    doc["security"] = json::array({{{"bearer", json::array()}}});
  }
  return doc;
}

}  // namespace shearbox::server
