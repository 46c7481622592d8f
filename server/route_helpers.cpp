#include "server/route_helpers.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>

#include "server/content_hash.hpp"
#include "server/documents.hpp"
#include "server/history_cursor.hpp"
#include "server/job_id.hpp"
#include "server/timestamps.hpp"

namespace shearbox::server {

std::optional<int> int_param(const Request& req, Response& res, const char* name, int fallback,
                             int lo, int hi) {
  if (!req.has_param(name)) return fallback;
  const std::string v = req.get_param_value(name);
  int n = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
  if (ec != std::errc() || p != v.data() + v.size() || n < lo || n > hi) {
    invalid_query(res, name,
                  std::string(name) + " must be an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "], got '" + v + "'");
    return std::nullopt;
  }
  return n;
}

void invalid_query(Response& res, const std::string& name, const std::string& detail) {
  json doc = problem(400, "/problems/invalid-query", "Invalid query parameter", detail);
  doc["errors"] = json::array({{{"parameter", name}, {"detail", detail}}});
  send_problem(res, doc);
}

bool json_or_csv_format(const Request& req, Response& res) {
  if (!req.has_param("format")) return true;
  const std::string format = req.get_param_value("format");
  if (format == "csv" || format == "json") return true;
  invalid_query(res, "format", "format must be json or csv");
  return false;
}

std::string percent_encode(const std::string& s) {
  std::string out;
  for (const unsigned char c : s) {
    if (std::isalnum(c) != 0 || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += "0123456789ABCDEF"[c >> 4];
      out += "0123456789ABCDEF"[c & 15];
    }
  }
  return out;
}

std::string etag_of(const std::string& body) {
  std::string tag = "\"";  // built by appending: GCC 12 warns falsely on "x" + std::string&&
  tag += fnv1a_hex(body);
  tag += '"';
  return tag;
}

bool wants_csv(const Request& req) {
  if (req.has_param("format")) return req.get_param_value("format") == "csv";
  const std::string accept = req.get_header_value("Accept");
  return accept.find("text/csv") != std::string::npos &&
         accept.find("application/json") == std::string::npos;
}

std::optional<json> json_body(const Request& req, Response& res, const char* what) {
  try {
    if (req.body.empty()) throw std::invalid_argument("the request body is empty");
    return json::parse(req.body);
  } catch (const std::exception& e) {
    send_problem(res, 400, "/problems/malformed-json", "The body is not valid JSON",
                 std::string(e.what()) + "; send the " + what +
                     " as a JSON object with 'Content-Type: application/json'");
    return std::nullopt;
  }
}

void send_spec_errors(Response& res, const SpecError& e, const char* what) {
  send_problem(res, invalid_spec_problem(e, what,
                                         "nothing was stored or run; each entry of errors names a "
                                         "field as a JSON pointer into the request"));
}

bool read_idempotency_key(const Request& req, Response& res, std::optional<std::string>& key) {
  if (!req.has_header("Idempotency-Key")) return true;
  const std::string k = req.get_header_value("Idempotency-Key");
  const bool ok = !k.empty() && k.size() <= 255 &&
                  std::all_of(k.begin(), k.end(), [](char c) { return c > 0x20 && c < 0x7f; });
  if (!ok) {
    send_problem(res, 400, "/problems/invalid-idempotency-key", "Invalid Idempotency-Key",
                 "the key must be 1 to 255 visible ASCII characters");
    return false;
  }
  key = k;
  return true;
}

void send_refusal(Response& res, JobManager::SubmitResult outcome, std::size_t queue_limit,
                  int retry_after_s, const std::string& what) {
  res.set_header("Retry-After", std::to_string(retry_after_s));
  if (outcome == JobManager::SubmitResult::full) {
    send_problem(res, 429, "/problems/queue-full", "The job queue is full",
                 "the queue holds at most " + std::to_string(queue_limit) +
                     " waiting jobs (the --queue-limit) and " + what +
                     " does not fit; nothing was stored, retry later");
    return;
  }
  send_problem(res, 503, "/problems/shutting-down", "The server is shutting down",
               "nothing was stored; retry once it is back");
}

JobRow queued_job_row(const JobSpec& spec, const std::string& label, const std::string& now) {
  JobRow r;
  r.id = new_job_id();
  r.status = "queued";
  r.preset = spec.preset;
  r.label = label;
  r.request_json = to_json(spec).dump();
  r.body_hash = fnv1a_hex(r.request_json);
  r.created = now;
  r.updated = now;
  return r;
}

void not_found(Response& res, const Resource& what, const std::string& id) {
  const std::string noun = what.noun;
  send_problem(
      res, 404, "/problems/" + noun + "-not-found", "No such " + noun,
      "there is no " + noun + " '" + id + "' (" + noun + " ids are 16 lower-case hex digits)");
}

void send_submitted(Response& res, const Resource& what, const std::string& id, bool created,
                    const json& doc) {
  res.set_header("Location", std::string(what.collection) + "/" + id);
  if (!created) res.set_header("Idempotent-Replayed", "true");
  send_json(res, created ? 201 : 200, doc);
}

void send_idempotency_conflict(Response& res, const Resource& what, const std::string& id) {
  const std::string noun = what.noun;
  json doc = problem(409, "/problems/idempotency-conflict",
                     "Idempotency-Key reused with a different request",
                     "the key was first used for " + noun + " " + id + " with another " + noun +
                         " spec; use a new key for a new " + noun);
  doc[noun + "_id"] = id;
  send_problem(res, doc);
}

void send_deletion(Response& res, Store::DeleteResult result, const Resource& what,
                   const std::string& id) {
  const std::string noun = what.noun;
  switch (result) {
    case Store::DeleteResult::deleted:
      res.status = 204;
      spdlog::info("{} {}_id={} transition=deleted", noun, noun, id);
      return;
    case Store::DeleteResult::not_found:
    case Store::DeleteResult::in_series:
      return not_found(res, what, id);
    case Store::DeleteResult::not_finished:
      return send_problem(res, 409, "/problems/not-finished", "The " + noun + " has not finished",
                          "cancel " + noun + " " + id + " first (POST " + what.collection + "/" +
                              id + "/cancel), then delete it");
  }
}

std::optional<JobRow> succeeded_job(Store& store, Response& res, const std::string& id) {
  std::optional<JobRow> row = is_job_id(id) ? store.get(id) : std::nullopt;
  if (!row) {
    not_found(res, kJob, id);
    return std::nullopt;
  }
  if (row->status != "succeeded") {
    json doc =
        problem(409, "/problems/no-results", "The job has no results",
                "job " + id + " is " + row->status + "; results exist once it has succeeded");
    doc["job_status"] = row->status;
    send_problem(res, doc);
    return std::nullopt;
  }
  return row;
}

std::optional<SeriesRow> find_series(Store& store, Response& res, const std::string& id) {
  std::optional<SeriesRow> s = is_job_id(id) ? store.get_series(id) : std::nullopt;
  if (!s) not_found(res, kSeries, id);
  return s;
}

std::vector<QueryParam> history_parameters() {
  return {{"limit", "integer", "page size, 1-200 (default 50)"},
          {"cursor", "string", "next_cursor of the previous page"},
          {"status", "string", "queued, running, succeeded, failed or cancelled"},
          {"preset", "string", "preset name A-K"},
          {"label", "string", "exact label"},
          {"created_after", "string", "RFC 3339 date-time (exclusive)"},
          {"created_before", "string", "RFC 3339 date-time (exclusive)"}};
}

std::optional<HistoryQuery> history_query(const Request& req, Response& res) {
  HistoryQuery q;
  const std::optional<int> limit = int_param(req, res, "limit", 50, 1, 200);
  if (!limit) return std::nullopt;
  q.limit = *limit;
  if (req.has_param("status")) {
    const std::string s = req.get_param_value("status");
    if (!is_terminal(s) && s != "queued" && s != "running") {
      invalid_query(
          res, "status",
          "status must be queued, running, succeeded, failed or cancelled, got '" + s + "'");
      return std::nullopt;
    }
    q.status = s;
  }
  if (req.has_param("preset")) q.preset = req.get_param_value("preset");
  if (req.has_param("label")) q.label = req.get_param_value("label");
  for (const char* name : {"created_after", "created_before"}) {
    if (!req.has_param(name)) continue;
    const std::optional<std::string> t = normalise_rfc3339(req.get_param_value(name));
    if (!t) {
      invalid_query(res, name,
                    std::string(name) +
                        " must be an RFC 3339 date-time such as "
                        "2026-01-31T12:00:00Z");
      return std::nullopt;
    }
    (std::string_view(name) == "created_after" ? q.created_after : q.created_before) = t;
  }
  if (req.has_param("cursor")) {
    const std::optional<std::int64_t> seq = decode_cursor(req.get_param_value("cursor"));
    if (!seq) {
      invalid_query(res, "cursor",
                    "the cursor is not one this server gave out (use next_cursor unchanged)");
      return std::nullopt;
    }
    q.before_seq = seq;
  }
  return q;
}

void set_next_page(json& body, const Request& req, const std::string& path, bool more,
                   std::int64_t last_seq) {
  body["next_cursor"] = nullptr;
  if (!more) return;
  const std::string cursor = encode_cursor(last_seq);
  body["next_cursor"] = cursor;
  std::string next;
  for (const auto& [k, v] : req.params)
    if (k != "cursor") next += percent_encode(k) + "=" + percent_encode(v) + "&";
  body["links"] = {{"next", path + "?" + next + "cursor=" + cursor}};
}

void send_tagged(const Request& req, Response& res, const std::string& body) {
  const std::string etag = etag_of(body);
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "no-cache");
  const std::string if_none_match = req.get_header_value("If-None-Match");
  if (!if_none_match.empty() && if_none_match == etag) {
    res.status = 304;
    return;
  }
  res.status = 200;
  res.set_content(body, "application/json");
}

void send_csv(Response& res, const std::string& filename, const std::string& csv) {
  res.set_header("Content-Disposition", "inline; filename=\"" + filename + "\"");
  res.set_content(csv, "text/csv; charset=utf-8; header=present");
}

void send_svg(Response& res, const std::string& svg) {
  res.set_header("Cache-Control", "private, max-age=3600");
  res.set_header("Content-Security-Policy", "default-src 'none'; style-src 'unsafe-inline'");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(svg, "image/svg+xml; charset=utf-8");
}

}  // namespace shearbox::server
