// The HTTP contract (docs/SERVICE.md, the OpenAPI document) against the real service and
// database, with a scripted engine so that busy workers, full queues and cancellation are
// under the test's control.
#include <set>

#include "server/sqlite.hpp"
#include "server/sqlite_store.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

std::string problem_type(const httplib::Result& r) {
  REQUIRE(r);
  CHECK(r->get_header_value("Content-Type") == "application/problem+json");
  const json doc = json::parse(r->body);
  CHECK(doc["status"] == r->status);
  CHECK(doc.contains("title"));
  return doc.value("type", "");
}

std::string labelled(const std::string& label, const std::string& preset = "D") {
  return json({{"preset", preset}, {"label", label}}).dump();
}

}  // namespace

TEST_CASE("submit answers 201 with Location and a queued status document stored in the DB") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const auto r = c.Post("/v1/jobs", kTinySpec, "application/json");
  REQUIRE(r);
  CHECK(r->status == 201);
  const json doc = json::parse(r->body);
  CHECK(r->get_header_value("Location") == "/v1/jobs/" + doc["id"].get<std::string>());
  CHECK(doc["status"] == "queued");
  CHECK(doc["attempt"] == 1);
  // The stored request is the normalised spec: every default filled in.
  CHECK(doc["request"]["specimen"]["box_length_mm"] == 22.0);
  CHECK(doc["request"]["material"].contains("friction"));
  CHECK(doc["request"]["test"]["max_displacement_mm"] == 0.3);
  CHECK(doc["links"]["self"] == r->get_header_value("Location"));
  // In the database before the answer: a second connection sees it at once.
  server::SqliteStore other(dir.file("jobs.db"), 1);
  const auto row = other.get(doc["id"].get<std::string>());
  REQUIRE(row);
  CHECK(row->request_json == doc["request"].dump());
  engine.release = true;
}

TEST_CASE("the status goes queued -> running -> succeeded with monotone progress") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return status(c, id)["progress"]["stage"] == "shearing"; }));
  const json running = status(c, id);
  CHECK(running["status"] == "running");
  CHECK(running["progress"]["fraction"] == 0.25);
  CHECK(running["progress"]["displacement_mm"] == doctest::Approx(0.25 * 0.3));
  CHECK(running["started"].is_string());
  CHECK(running["finished"].is_null());
  engine.release = true;
  REQUIRE(eventually([&] { return has_status(c, id, "succeeded"); }));
  const json done = status(c, id);
  CHECK(done["finished"].is_string());
  CHECK(done["summary"]["peak_phi_ds_deg"] == 30.5);
  CHECK(done["summary"]["critical_phi_ds_deg"] == 24.5);
  CHECK(done["summary"]["critical_source"] == "end_of_test");
  CHECK(done["error"].is_null());
  CHECK(done["links"].contains("curves"));
  CHECK_FALSE(done["links"].contains("cancel"));
}

TEST_CASE("ETag and If-None-Match give 304, wait_s holds until the stage changes") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return status(c, id)["progress"]["stage"] == "shearing"; }));
  // The engine now waits; once its progress row is written the document stays the same.
  std::string etag;
  REQUIRE(eventually([&] {
    const std::string before = etag;
    etag = c.Get("/v1/jobs/" + id)->get_header_value("ETag");
    return !etag.empty() && etag == before;
  }));
  auto again = c.Get("/v1/jobs/" + id, {{"If-None-Match", etag}});
  REQUIRE(again);
  CHECK(again->status == 304);
  CHECK(again->body.empty());
  CHECK(again->get_header_value("ETag") == etag);

  // A long-poll returns when the job moves on; nothing moves until the engine is released.
  auto poll = std::thread([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    engine.release = true;
  });
  auto c2 = srv.client();
  const auto held = c2.Get("/v1/jobs/" + id + "?wait_s=30");
  poll.join();
  REQUIRE(held);
  CHECK(held->status == 200);
  const json moved = json::parse(held->body);
  CHECK((moved["status"] != "running" || moved["progress"]["stage"] != "shearing"));
  CHECK(held->get_header_value("ETag") != etag);

  auto bad = c.Get("/v1/jobs/" + id + "?wait_s=61");
  CHECK(bad->status == 400);
  CHECK(problem_type(bad) == "/problems/invalid-query");
}

TEST_CASE("malformed JSON is 400, an invalid spec is 422 with JSON pointers, nothing is stored") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  auto r = c.Post("/v1/jobs", "{\"preset\": \"D\",", "application/json");
  CHECK(r->status == 400);
  CHECK(problem_type(r) == "/problems/malformed-json");
  r = c.Post("/v1/jobs", "", "application/json");
  CHECK(r->status == 400);

  r = c.Post("/v1/jobs", R"({"preset":"Z","test":{"max_displacement_mm":-1},"colour":"red"})",
             "application/json");
  CHECK(r->status == 422);
  CHECK(problem_type(r) == "/problems/invalid-spec");
  std::set<std::string> pointers;
  const json invalid = json::parse(r->body);
  for (const json& e : invalid["errors"]) {
    CHECK_FALSE(e["detail"].get<std::string>().empty());
    pointers.insert(e["pointer"].get<std::string>());
  }
  CHECK(pointers.count("/preset") == 1);
  CHECK(pointers.count("/test/max_displacement_mm") == 1);
  CHECK(pointers.count("/colour") == 1);

  r = c.Post("/v1/jobs", R"({"specimen":{"box_length_mm":"long"}})", "application/json");
  CHECK(r->status == 422);
  CHECK(json::parse(r->body)["errors"][0]["pointer"] == "/specimen/box_length_mm");

  // The engine's own limits are enforced at submission, with the limit named.
  r = c.Post("/v1/jobs", R"({"specimen":{"box_length_mm":200,"box_height_mm":150,"d50_mm":0.3}})",
             "application/json");
  CHECK(r->status == 422);
  const json too_big = json::parse(r->body);
  CHECK(too_big["errors"][0]["pointer"] == "/specimen");
  CHECK(too_big["errors"][0]["detail"].get<std::string>().find("limit") != std::string::npos);

  const json history = body_of(c.Get("/v1/jobs"));
  CHECK(history["jobs"].empty());
  CHECK(engine.started == 0);
}

TEST_CASE("unknown jobs and paths are 404, wrong methods 405 with Allow") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  auto r = c.Get("/v1/jobs/0123456789abcdef");
  CHECK(r->status == 404);
  CHECK(problem_type(r) == "/problems/job-not-found");
  for (const char* bad : {"/v1/jobs/1'%20OR%20'1'='1", "/v1/jobs/ABCDEF0123456789", "/v1/jobs/..",
                          "/v1/jobs/0123456789abcdef0"}) {
    r = c.Get(bad);
    CHECK_MESSAGE(r->status == 404, bad);
  }
  r = c.Get("/v1/nothing-here");
  CHECK(r->status == 404);
  CHECK(problem_type(r) == "/problems/not-found");
  r = c.Get("/v1/presets/Z");
  CHECK(r->status == 404);

  r = c.Put("/v1/jobs", "{}", "application/json");
  CHECK(r->status == 405);
  CHECK(problem_type(r) == "/problems/method-not-allowed");
  CHECK(r->get_header_value("Allow") == "GET, POST, HEAD");
  r = c.Post("/v1/jobs/0123456789abcdef", "{}", "application/json");
  CHECK(r->status == 405);
  CHECK(r->get_header_value("Allow") == "DELETE, GET, HEAD");
  r = c.Delete("/v1/presets");
  CHECK(r->status == 405);
}

TEST_CASE("a broken HTTP request or header gets a problem document, and the server goes on") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  std::string raw = raw_request(srv.port(), "GARBAGE\r\n\r\n");
  CHECK(raw.rfind("HTTP/1.1 400", 0) == 0);
  CHECK(raw.find("application/problem+json") != std::string::npos);
  raw =
      raw_request(srv.port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: lots\r\n\r\n");
  CHECK(raw.rfind("HTTP/1.1 400", 0) == 0);
  auto c = srv.client();
  const auto r = c.Post("/v1/jobs", {{"Idempotency-Key", std::string(300, 'k')}}, kTinySpec,
                        "application/json");
  CHECK(r->status == 400);
  CHECK(problem_type(r) == "/problems/invalid-idempotency-key");
  CHECK(c.Get("/v1/health")->status == 200);
}

TEST_CASE("bodies: too large is 413, chunked is 411, a form-encoded body over 8 KiB is 413") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine);
  cfg.max_body_bytes = 16 * 1024;
  TestServer srv(dir.file("jobs.db"), cfg);
  auto c = srv.client();
  const std::string big = R"({"label":")" + std::string(20000, 'x') + R"("})";
  auto r = c.Post("/v1/jobs", big, "application/json");
  REQUIRE(r);
  CHECK(r->status == 413);
  CHECK(problem_type(r) == "/problems/body-too-large");

  // curl -d without a Content-Type: the library's own 8 KiB cap, turned into a problem document.
  auto c2 = srv.client();
  const std::string form = R"({"label":")" + std::string(9000, 'x') + R"("})";
  r = c2.Post("/v1/jobs", form, "application/x-www-form-urlencoded");
  REQUIRE(r);
  CHECK(r->status == 413);
  CHECK(problem_type(r) == "/problems/body-too-large");
  CHECK(r->body.find("Content-Type: application/json") != std::string::npos);

  // Chunked bodies (unbounded in httplib 0.11) and a job spec without a length: 411.
  std::string raw = raw_request(srv.port(),
                                "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                                "application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
                                "2\r\n{}\r\n0\r\n\r\n");
  CHECK(raw.rfind("HTTP/1.1 411", 0) == 0);
  CHECK(raw.find("/problems/length-required") != std::string::npos);
  raw = raw_request(srv.port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  CHECK(raw.rfind("HTTP/1.1 411", 0) == 0);
  // Requests without a body need no length (curl -X DELETE sends none): answered, not hung.
  raw = raw_request(srv.port(),
                    "DELETE /v1/jobs/0123456789abcdef HTTP/1.1\r\nHost: x\r\nConnection: "
                    "close\r\n\r\n");
  CHECK(raw.rfind("HTTP/1.1 404", 0) == 0);

  // A small form-encoded body (curl -d @spec.json) is still read as the JSON it is.
  auto c4 = srv.client();
  r = c4.Post("/v1/jobs", kTinySpec, "application/x-www-form-urlencoded");
  CHECK(r->status == 201);
  CHECK(body_of(c4.Get("/v1/jobs"))["jobs"].size() == 1);
  engine.release = true;
}

TEST_CASE("a full queue answers 429 with Retry-After and stores nothing") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1, 2));
  auto c = srv.client();
  const std::string running = submit(c);
  REQUIRE(eventually([&] { return has_status(c, running, "running"); }));
  submit(c);
  submit(c);
  const auto r = c.Post("/v1/jobs", kTinySpec, "application/json");
  REQUIRE(r);
  CHECK(r->status == 429);
  CHECK(problem_type(r) == "/problems/queue-full");
  CHECK(std::stoi(r->get_header_value("Retry-After")) > 0);
  CHECK(body_of(c.Get("/v1/jobs"))["jobs"].size() == 3);
  const json health = body_of(c.Get("/v1/health"));
  CHECK(health["queue"]["depth"] == 2);
  CHECK(health["queue"]["limit"] == 2);
  // Room again once one leaves the queue.
  REQUIRE(c.Post("/v1/jobs/" + running + "/cancel", "", "application/json")->status == 202);
  REQUIRE(eventually([&] { return has_status(c, running, "cancelled"); }));
  REQUIRE(eventually([&] { return body_of(c.Get("/v1/health"))["queue"]["depth"] == 1; }));
  CHECK(c.Post("/v1/jobs", kTinySpec, "application/json")->status == 201);
  engine.release = true;
}

TEST_CASE("idempotency: the same key and body give one job, another body 409") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const httplib::Headers key = {{"Idempotency-Key", "lab-42-series-1"}};
  const auto a = c.Post("/v1/jobs", key, kTinySpec, "application/json");
  REQUIRE(a);
  CHECK(a->status == 201);
  // The same request with other whitespace and an explicit default is the same request.
  json same_request = small_preset_d();
  same_request["test"]["normal_stress_kPa"] = 100;
  const std::string same = same_request.dump(2);
  const auto b = c.Post("/v1/jobs", key, same, "application/json");
  REQUIRE(b);
  CHECK(b->status == 200);
  CHECK(b->get_header_value("Location") == a->get_header_value("Location"));
  CHECK(json::parse(b->body)["id"] == json::parse(a->body)["id"]);
  const auto d = c.Post("/v1/jobs", key, labelled("other"), "application/json");
  REQUIRE(d);
  CHECK(d->status == 409);
  CHECK(problem_type(d) == "/problems/idempotency-conflict");
  CHECK(body_of(c.Get("/v1/jobs"))["jobs"].size() == 1);
  // Another key is another job.
  const auto e =
      c.Post("/v1/jobs", {{"Idempotency-Key", "lab-42-series-2"}}, kTinySpec, "application/json");
  CHECK(e->status == 201);
  CHECK(body_of(c.Get("/v1/jobs"))["jobs"].size() == 2);
  engine.release = true;
}

TEST_CASE("cancel: a queued job at once, a running one frees its worker, finished ones are 409") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1));
  auto c = srv.client();
  const std::string first = submit(c);
  REQUIRE(eventually([&] { return has_status(c, first, "running"); }));
  const std::string second = submit(c);
  const std::string third = submit(c);

  auto r = c.Post("/v1/jobs/" + second + "/cancel", "", "application/json");
  CHECK(r->status == 202);
  CHECK(json::parse(r->body)["status"] == "cancelled");
  r = c.Post("/v1/jobs/" + second + "/cancel", "", "application/json");
  CHECK(r->status == 409);
  CHECK(problem_type(r) == "/problems/already-finished");

  // A running job cannot be deleted, only cancelled.
  r = c.Delete("/v1/jobs/" + first);
  CHECK(r->status == 409);
  r = c.Post("/v1/jobs/" + first + "/cancel", "", "application/json");
  CHECK(r->status == 202);
  REQUIRE(eventually([&] { return has_status(c, first, "cancelled"); }));
  // The worker is free again: the next job starts.
  REQUIRE(eventually([&] { return has_status(c, third, "running"); }, std::chrono::seconds(5)));
  CHECK(engine.cancelled == 1);
  CHECK(status(c, first)["finished"].is_string());

  // Deleting a finished job removes it and its results.
  CHECK(c.Delete("/v1/jobs/" + second)->status == 204);
  CHECK(c.Get("/v1/jobs/" + second)->status == 404);
  CHECK(c.Delete("/v1/jobs/" + second)->status == 404);
  CHECK(c.Post("/v1/jobs/0123456789abcdef/cancel", "", "application/json")->status == 404);
  engine.release = true;
  REQUIRE(eventually([&] { return has_status(c, third, "succeeded"); }));
  CHECK(c.Post("/v1/jobs/" + third + "/cancel", "", "application/json")->status == 409);
}

TEST_CASE("status, history and health answer while every worker is busy") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 2));
  auto c = srv.client();
  const std::string a = submit(c), b = submit(c), queued = submit(c);
  REQUIRE(eventually([&] { return has_status(c, a, "running") && has_status(c, b, "running"); }));
  for (int k = 0; k < 20; ++k) {
    CHECK(c.Get("/v1/jobs/" + a)->status == 200);
    CHECK(c.Get("/v1/jobs?status=running")->status == 200);
  }
  CHECK(body_of(c.Get("/v1/jobs?status=running"))["jobs"].size() == 2);
  CHECK(has_status(c, queued, "queued"));
  const json health = body_of(c.Get("/v1/health"));
  CHECK(health["status"] == "ok");
  CHECK(health["database"]["kind"] == "sqlite");
  CHECK(health["database"]["reachable"] == true);
  CHECK(health["running"] == 2);
  CHECK(health["workers"]["alive"] == 2);
  CHECK(c.Get("/metrics")->status == 200);
  engine.release = true;
  REQUIRE(eventually([&] { return has_status(c, queued, "succeeded"); }));
}

TEST_CASE("core budget: one core runs one job at a time, in queue order") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine, 2);
  cfg.jobs.cores = 1;  // two workers, one core: the second job waits for the first's core
  TestServer srv(dir.file("jobs.db"), cfg);
  auto c = srv.client();
  const std::string a = submit(c), b = submit(c);
  REQUIRE(eventually([&] { return has_status(c, a, "running"); }));
  // Give the second worker every chance to start b if the budget did not hold it back.
  for (int k = 0; k < 50 && engine.started.load() < 2; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(engine.started.load() == 1);
  CHECK(has_status(c, b, "queued"));
  engine.release = true;
  REQUIRE(eventually([&] { return has_status(c, b, "succeeded"); }));
  CHECK(has_status(c, a, "succeeded"));
}

TEST_CASE("history: newest first, filters, pagination that neither repeats nor skips") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1));
  auto c = srv.client();
  std::vector<std::string> ids;  // oldest first
  for (int k = 0; k < 7; ++k)
    ids.push_back(submit(c, labelled(k % 2 == 0 ? "even" : "odd", k < 3 ? "A" : "D")));
  REQUIRE(eventually([&] { return has_status(c, ids.back(), "succeeded"); }));

  // Pages of 3 while new jobs keep arriving: exactly the 7 earlier ones, newest first.
  std::vector<std::string> seen;
  std::string cursor;
  for (int page = 0; page < 10; ++page) {
    const json p = body_of(c.Get("/v1/jobs?limit=3" + (cursor.empty() ? "" : "&cursor=" + cursor)));
    for (const json& j : p["jobs"]) seen.push_back(j["id"]);
    submit(c, labelled("late"));
    if (p["next_cursor"].is_null()) break;
    cursor = p["next_cursor"];
    CHECK(p["links"]["next"].get<std::string>().find(cursor) != std::string::npos);
  }
  std::vector<std::string> expected(ids.rbegin(), ids.rend());
  CHECK(seen == expected);

  const json even = body_of(c.Get("/v1/jobs?label=even&limit=200"));
  CHECK(even["jobs"].size() == 4);
  for (const json& j : even["jobs"]) CHECK(j["label"] == "even");
  const json preset_a = body_of(c.Get("/v1/jobs?preset=A"));
  CHECK(preset_a["jobs"].size() == 3);
  for (const json& j : preset_a["jobs"]) CHECK(j["preset"] == "A");
  CHECK(body_of(c.Get("/v1/jobs?status=cancelled"))["jobs"].empty());
  CHECK(body_of(c.Get("/v1/jobs?preset=A&label=odd"))["jobs"].size() == 1);

  // Time range: strictly after the 4th job's creation, strictly before the 6th's.
  const std::string t3 = status(c, ids[3])["created"], t5 = status(c, ids[5])["created"];
  const json range = body_of(c.Get("/v1/jobs?created_after=" + t3 + "&created_before=" + t5));
  std::set<std::string> in_range;
  for (const json& j : range["jobs"]) in_range.insert(j["id"]);
  CHECK(in_range.count(ids[3]) == 0);
  CHECK(in_range.count(ids[5]) == 0);
  CHECK(body_of(c.Get("/v1/jobs?created_before=2000-01-01T00:00:00Z"))["jobs"].empty());
  CHECK(body_of(c.Get("/v1/jobs?created_after=2000-01-01T00:00:00%2B02:00&limit=200"))["jobs"]
            .size() >= 7);

  CHECK(c.Get("/v1/jobs?cursor=nonsense")->status == 400);
  CHECK(c.Get("/v1/jobs?limit=0")->status == 400);
  CHECK(c.Get("/v1/jobs?limit=201")->status == 400);
  CHECK(c.Get("/v1/jobs?status=done")->status == 400);
  CHECK(c.Get("/v1/jobs?created_after=yesterday")->status == 400);
}

TEST_CASE("result routes: curves as JSON and CSV with column selection, parameters with units") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  const std::string no_bands = submit(c, R"({"preset":"D","analysis":{"bands":false}})");
  REQUIRE(eventually([&] { return has_status(c, no_bands, "succeeded"); }));
  const std::string base = "/v1/jobs/" + id;

  const json curves = body_of(c.Get(base + "/curves"));
  CHECK(curves["units"]["shear_stress_kPa"] == "kPa");
  CHECK(curves["columns"]["stress_ratio"].size() == 3);
  CHECK(curves["order"][0] == "displacement_mm");

  auto csv = c.Get(base + "/curves?format=csv");
  CHECK(csv->get_header_value("Content-Type").rfind("text/csv", 0) == 0);
  CHECK(csv->body.substr(0, csv->body.find('\n')) ==
        "displacement_mm,stress_ratio,shear_stress_kPa");
  auto by_accept = c.Get(base + "/curves", {{"Accept", "text/csv"}});
  CHECK(by_accept->body == csv->body);
  auto some = c.Get(base + "/curves?format=csv&columns=shear_stress_kPa,displacement_mm");
  CHECK(some->body == "shear_stress_kPa,displacement_mm\n0,0\n40,0.1\n60,0.2\n");
  const json some_json = body_of(c.Get(base + "/curves?columns=stress_ratio"));
  CHECK(some_json["columns"].size() == 1);
  CHECK(c.Get(base + "/curves?columns=colour")->status == 400);

  const json params = body_of(c.Get(base + "/parameters"));
  CHECK(params["parameters"]["peak_phi_ds_deg"]["value"] == 30.5);
  CHECK(params["parameters"]["peak_phi_ds_deg"]["unit"] == "deg");
  CHECK(params["parameters"]["peak_phi_ds_deg"]["displacement_mm"] == 0.2);
  CHECK(params["parameters"]["peak_shear_stress_kPa"]["unit"] == "kPa");
  // Critical values say where their averaging began; the source is a label, not a value.
  CHECK(params["parameters"]["critical_phi_ds_deg"]["from_displacement_mm"] == 0.1);
  CHECK(params["parameters"]["critical_source"]["value"] == "end_of_test");
  CHECK_FALSE(params["parameters"]["critical_source"].contains("from_displacement_mm"));

  CHECK(body_of(c.Get(base + "/bands"))["bands"]["theta_C_deg"] == 30.0);
  const json fields = body_of(c.Get(base + "/fields"));
  REQUIRE(fields["snapshots"].size() == 2);
  CHECK(fields["snapshots"][1]["displacement_mm"] == 0.2);
  const json f1 = body_of(c.Get(fields["snapshots"][1]["link"].get<std::string>()));
  CHECK(f1["e12"][1] == 0.04);
  CHECK(c.Get(base + "/fields/2")->status == 404);
  CHECK(c.Get(base + "/fields/x")->status == 404);
  CHECK(body_of(c.Get(base + "/columns"))["snapshots"][0]["displacement_mm"] == 0.2);

  // A switched-off analysis is "not computed".
  auto r = c.Get("/v1/jobs/" + no_bands + "/bands");
  CHECK(r->status == 404);
  CHECK(problem_type(r) == "/problems/not-computed");
}

TEST_CASE("results of a job that has not succeeded are 409") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  for (const char* section : {"/curves", "/parameters", "/bands", "/fields", "/columns"}) {
    const auto r = c.Get("/v1/jobs/" + id + section);
    CHECK(r->status == 409);
    CHECK(problem_type(r) == "/problems/no-results");
  }
  engine.release = true;
}

TEST_CASE("the OpenAPI document lists exactly the routes that are served") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string done = submit(c);
  REQUIRE(eventually([&] { return has_status(c, done, "succeeded"); }));
  const json doc = body_of(c.Get("/v1/openapi.json"));
  CHECK(doc["openapi"].get<std::string>().rfind("3.", 0) == 0);
  CHECK(doc["components"]["schemas"]["JobSpec"]["properties"]["specimen"]["properties"]
           ["box_length_mm"]["x-unit"] == "mm");

  const std::vector<std::string> methods = {"get", "post", "put", "patch", "delete"};
  int served = 0;
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const std::string& m : methods) {
      std::string url = path;
      // A fresh job for each route that may change one, the finished one elsewhere.
      const bool changes = m != "get" && path.find("{id}") != std::string::npos;
      const std::string id = changes ? submit(c) : done;
      for (const auto& [from, to] : {std::pair<std::string, std::string>{"{id}", id},
                                     {"{k}", "0"},
                                     {"{name}", "D"},
                                     {"{file}", "app.js"}})
        if (const auto pos = url.find(from); pos != std::string::npos)
          url.replace(pos, from.size(), to);
      httplib::Result r = m == "get"     ? c.Get(url)
                          : m == "post"  ? c.Post(url, kTinySpec, "application/json")
                          : m == "put"   ? c.Put(url, "{}", "application/json")
                          : m == "patch" ? c.Patch(url, "{}", "application/json")
                                         : c.Delete(url);
      REQUIRE(r);
      const bool documented = ops.contains(m);
      if (documented) {
        ++served;
        CHECK_MESSAGE(r->status != 405, m, " ", url);
        CHECK_MESSAGE(r->body.find("/problems/not-found") == std::string::npos, m, " ", url);
        CHECK_MESSAGE(ops[m]["responses"].contains(std::to_string(r->status)), m, " ", url,
                      " answered ", r->status);
      } else {
        CHECK_MESSAGE(r->status == 405, m, " ", url);
        std::string allow = r->get_header_value("Allow");
        for (const std::string& d : methods) {
          std::string upper = d;
          for (char& ch : upper) ch = static_cast<char>(std::toupper(ch));
          CHECK((allow.find(upper) != std::string::npos) == ops.contains(d));
        }
      }
    }
  }
  std::size_t routes = srv.service().routes().size();
  CHECK(served == static_cast<int>(routes));
  // Paths that are not in the document are not served.
  for (const char* p : {"/index.html", "/jobs", "/pages", "/v1", "/v1/job",
                        "/v1/jobs/"
                        "0123456789abcdef/results",
                        "/v1/presets/D/spec", "/v2/jobs"})
    CHECK_MESSAGE(c.Get(p)->status == 404, p);
}

TEST_CASE("a bearer token, when set, is required on every request") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine);
  cfg.token = "s3cret";
  TestServer srv(dir.file("jobs.db"), cfg);
  auto c = srv.client();
  for (const char* p : {"/v1/health", "/metrics", "/v1/jobs", "/v1/openapi.json"}) {
    const auto r = c.Get(p);
    CHECK(r->status == 401);
    CHECK(r->get_header_value("WWW-Authenticate").rfind("Bearer", 0) == 0);
  }
  CHECK(c.Post("/v1/jobs", kTinySpec, "application/json")->status == 401);
  CHECK(c.Get("/v1/health", {{"Authorization", "Bearer wrong"}})->status == 401);
  c.set_bearer_token_auth("s3cret");
  CHECK(c.Get("/v1/health")->status == 200);
  CHECK(c.Post("/v1/jobs", kTinySpec, "application/json")->status == 201);
  engine.release = true;
}

TEST_CASE("metrics in Prometheus text format count jobs and requests") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return has_status(c, id, "succeeded"); }));
  const auto r = c.Get("/metrics");
  CHECK(r->get_header_value("Content-Type").rfind("text/plain", 0) == 0);
  CHECK(r->body.find("shearbox_jobs{status=\"succeeded\"} 1") != std::string::npos);
  CHECK(r->body.find("shearbox_queue_depth 0") != std::string::npos);
  CHECK(r->body.find("shearbox_engine_runs_total{outcome=\"succeeded\"} 1") != std::string::npos);
  // A request is counted once its answer has been sent, so look until it shows.
  CHECK(eventually([&] {
    const std::string m = c.Get("/metrics")->body;
    return m.find(
               "shearbox_http_requests_total{method=\"POST\",route=\"/v1/jobs\",status=\"201\"} "
               "1") != std::string::npos &&
           m.find("route=\"/v1/jobs/{id}\"") != std::string::npos;
  }));
}

TEST_CASE("presets are served as full specs") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const json list = body_of(c.Get("/v1/presets"));
  CHECK(list["presets"].size() == preset_names().size());
  const json d = body_of(c.Get("/v1/presets/D"));
  CHECK(d == to_json(preset_spec("D")));
}

TEST_CASE("restart: finished jobs stay, running ones run again with attempt 2, queued ones run") {
  TempDir dir;
  std::string done, interrupted, waiting;
  {
    ScriptedEngine engine;
    engine.release = true;
    TestServer srv(dir.file("jobs.db"), scripted(engine, 1));
    auto c = srv.client();
    done = submit(c);
    REQUIRE(eventually([&] { return has_status(c, done, "succeeded"); }));
    engine.release = false;
    interrupted = submit(c);
    waiting = submit(c);
    REQUIRE(eventually([&] { return has_status(c, interrupted, "running"); }));
    srv.stop();  // graceful, default policy: the running job goes back to the queue
  }
  {
    server::SqliteStore store(dir.file("jobs.db"), 1);
    CHECK(store.get(interrupted)->status == "queued");
    CHECK(store.get(interrupted)->attempt == 2);
    CHECK(store.get(waiting)->attempt == 1);
  }
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1));
  auto c = srv.client();
  REQUIRE(eventually([&] { return has_status(c, waiting, "succeeded"); }));
  const json again = status(c, interrupted);
  CHECK(again["status"] == "succeeded");
  CHECK(again["attempt"] == 2);
  CHECK(status(c, done)["attempt"] == 1);
  CHECK(c.Get("/v1/jobs/" + done + "/curves")->status == 200);
  CHECK(engine.started == 2);
}

TEST_CASE("the finish policy lets a running job finish on shutdown") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine, 1);
  cfg.jobs.shutdown = server::ShutdownPolicy::finish;
  std::string id;
  {
    TestServer srv(dir.file("jobs.db"), cfg);
    auto c = srv.client();
    id = submit(c);
    REQUIRE(eventually([&] { return has_status(c, id, "running"); }));
    std::thread release([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      engine.release = true;
    });
    srv.stop();
    release.join();
  }
  server::SqliteStore store(dir.file("jobs.db"), 1);
  CHECK(store.get(id)->status == "succeeded");
  CHECK(store.result(id, "curves_csv").has_value());
}

namespace {
// Replaces a stored result section of a job in the database, behind the server's back.
void overwrite_section(const TempDir& dir, const std::string& id, const char* section,
                       const std::string& content) {
  server::Connection db(dir.file("jobs.db"), false, 5000);
  db.prepare("UPDATE results SET content = ?3 WHERE job_id = ?1 AND section = ?2")
      .bind(1, id)
      .bind(2, section)
      .bind(3, content)
      .run();
}
}  // namespace

TEST_CASE("an exception in a handler is a 500 problem document that leaks nothing") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return has_status(c, id, "succeeded"); }));
  // Damage a stored section behind the server's back: parsing it throws in the handler.
  overwrite_section(dir, id, "parameters", "{\"broken");
  const auto r = c.Get("/v1/jobs/" + id + "/parameters");
  REQUIRE(r);
  CHECK(r->status == 500);
  CHECK(problem_type(r) == "/problems/internal");
  CHECK(r->body.find("parse") == std::string::npos);
  CHECK_FALSE(r->has_header("EXCEPTION_WHAT"));
  CHECK(c.Get("/v1/jobs/" + id + "/curves")->status == 200);  // and it goes on serving
}

TEST_CASE("a job stored before the end-of-test fallback keeps its null critical values") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return has_status(c, id, "succeeded"); }));
  // The parameters an older version stored: no critical_source, a null critical value.
  overwrite_section(dir, id, "parameters",
                    R"({"critical_phi_ds_deg":null,"critical_state_reached":false})");
  const json params = body_of(c.Get("/v1/jobs/" + id + "/parameters"))["parameters"];
  CHECK(params["critical_phi_ds_deg"]["value"].is_null());
  CHECK(params["critical_state_reached"]["value"] == false);
  CHECK_FALSE(params.contains("critical_source"));
}
