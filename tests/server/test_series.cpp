// Series through the real service and database (issue 25), with the scripted engine: one
// transaction for a series' jobs, the status that follows them, the envelope, cancel and
// delete of every job, idempotency, history, and a restart.
#include "server/sqlite.hpp"
#include "support.hpp"
#include "support/xml_check.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

// The small preset-D job at the given stresses.
std::string series_body(const std::vector<double>& stresses_kPa) {
  json r = small_preset_d();
  r["normal_stresses_kPa"] = stresses_kPa;
  return r.dump();
}
const std::string kTinySeries = series_body({500, 100, 300});

std::string problem_of(const httplib::Result& r) {
  REQUIRE(r);
  CHECK(r->get_header_value("Content-Type") == "application/problem+json");
  return json::parse(r->body).value("type", "");
}

json submit_series(httplib::Client& c, const std::string& body = kTinySeries) {
  const auto r = c.Post("/v1/series", body, "application/json");
  REQUIRE(r);
  REQUIRE_MESSAGE(r->status == 201, r->body);
  const json doc = json::parse(r->body);
  CHECK(r->get_header_value("Location") == "/v1/series/" + doc["id"].get<std::string>());
  return doc;
}

json series(httplib::Client& c, const std::string& id) {
  const auto r = c.Get("/v1/series/" + id);
  REQUIRE(r);
  REQUIRE(r->status == 200);
  return json::parse(r->body);
}

bool series_is(httplib::Client& c, const std::string& id, const std::string& s) {
  return series(c, id)["status"] == s;
}

std::size_t rows(const std::string& db, const char* sql) {
  Connection conn(db, true, 1000);
  Statement s = conn.prepare(sql);
  REQUIRE(s.step());
  return static_cast<std::size_t>(s.integer(0));
}

// The scripted engine, failing the job at 300 kPa as an unstable run does.
server::JobRunner failing_at_300(ScriptedEngine& engine) {
  return [inner = engine.runner()](const JobSpec& spec, const RunControl& control,
                                   int threads) -> std::optional<JobOutput> {
    if (spec.test.normal_stress_kPa == 300)
      throw JobFailed({{"type", "/problems/numerical-instability"},
                       {"title", "The run became unstable"},
                       {"status", 500},
                       {"detail", "scripted failure"}});
    return inner(spec, control, threads);
  };
}

}  // namespace

TEST_CASE("series: 201 with one queued job per stress, then succeeded with the envelope") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 2));
  auto c = srv.client();
  const json doc = submit_series(c);
  const std::string id = doc["id"];
  CHECK(doc["status"] == "queued");
  CHECK(doc["normal_stresses_kPa"] == json::array({100.0, 300.0, 500.0}));
  REQUIRE(doc["jobs"].size() == 3);
  CHECK(rows(dir.file("jobs.db"), "SELECT count(*) FROM jobs WHERE series_id IS NOT NULL") == 3);
  for (const json& j : doc["jobs"]) {
    CHECK(j["series_id"] == id);
    const json job = status(c, j["id"]);
    CHECK(job["links"]["series"] == "/v1/series/" + id);
    CHECK(job["request"]["test"]["normal_stress_kPa"] == j["normal_stress_kPa"]);
  }
  REQUIRE(eventually([&] { return series_is(c, id, "running"); }));
  CHECK(c.Get("/v1/series/" + id + "/envelope")->status == 409);
  CHECK(problem_of(c.Get("/v1/series/" + id + "/export?format=ags4")) == "/problems/no-envelope");
  // No envelope plot until the envelope exists: an empty list and a 404.
  CHECK(body_of(c.Get("/v1/series/" + id + "/plots"))["plots"].empty());
  CHECK(problem_of(c.Get("/v1/series/" + id + "/plots/envelope.svg")) == "/problems/no-plot");

  engine.release = true;
  // wait_s holds until a job changes; the series ends succeeded with the envelope stored.
  REQUIRE(eventually([&] {
    const auto r = c.Get("/v1/series/" + id + "?wait_s=2");
    return r && json::parse(r->body)["status"] == "succeeded";
  }));
  const json done = series(c, id);
  // ETag and If-None-Match as for a job (on the finished series, which no longer changes).
  const std::string etag = c.Get("/v1/series/" + id)->get_header_value("ETag");
  CHECK(!etag.empty());
  CHECK(c.Get("/v1/series/" + id, {{"If-None-Match", etag}})->status == 304);
  CHECK(c.Get("/v1/series/" + id, {{"If-None-Match", "\"other\""}})->status == 200);
  CHECK(done["progress"]["fraction"] == 1.0);
  CHECK(done["progress"]["jobs_succeeded"] == 3);
  // The scripted runs all give 30.5 deg: a line through the origin.
  const json& peak = done["envelope"]["peak"];
  CHECK(peak["phi_deg"].get<double>() == doctest::Approx(30.5).epsilon(1e-9));
  CHECK(std::fabs(peak["cohesion_kPa"].get<double>()) < 1e-9);
  CHECK(peak["points"].size() == 3);
  const json env = body_of(c.Get("/v1/series/" + id + "/envelope"));
  CHECK(env["series_id"] == id);
  CHECK(env["peak"] == peak);
  const auto csv = c.Get("/v1/series/" + id + "/envelope?format=csv");
  CHECK(csv->status == 200);
  CHECK(csv->get_header_value("Content-Type").rfind("text/csv", 0) == 0);
  CHECK(csv->body.rfind("row,state,job_id,normal_stress_kPa", 0) == 0);
  CHECK(c.Get("/v1/series/" + id + "/envelope?format=xml")->status == 400);
  // The envelope plot, linked from the series document and its plot list.
  CHECK(done["links"]["envelope_svg"] == "/v1/series/" + id + "/plots/envelope.svg");
  const json plots = body_of(c.Get("/v1/series/" + id + "/plots"));
  REQUIRE(plots["plots"].size() == 1);
  CHECK(plots["plots"][0]["link"] == done["links"]["envelope_svg"]);
  const auto svg = c.Get(done["links"]["envelope_svg"].get<std::string>());
  REQUIRE(svg);
  CHECK(svg->status == 200);
  CHECK(svg->get_header_value("Content-Type").rfind("image/svg+xml", 0) == 0);
  CHECK(xml_problem(svg->body) == "");
  CHECK(svg->body.find("data-series=\"peak_points\"") != std::string::npos);
  CHECK(problem_of(c.Get("/v1/series/" + id + "/plots/stress_ratio.svg")) == "/problems/no-plot");
  CHECK(problem_of(c.Get("/v1/series/0123456789abcdef/plots/envelope.svg")) ==
        "/problems/series-not-found");
  const auto ags = c.Get("/v1/series/" + id + "/export?format=ags4");
  CHECK(ags->status == 200);
  CHECK(ags->body.rfind("\"GROUP\",\"PROJ\"\r\n", 0) == 0);
  CHECK(ags->body.find("\"GROUP\",\"SHBT\"") != std::string::npos);
  CHECK(c.Get("/v1/series/" + id + "/export?format=csv")->status == 400);
  const auto job_ags = c.Get("/v1/jobs/" + done["jobs"][0]["id"].get<std::string>() + "/export");
  CHECK(job_ags->status == 200);
  CHECK(job_ags->body.find("\"SHBG_PHI\"") != std::string::npos);
  CHECK(c.Get("/v1/series/0123456789abcdef")->status == 404);
  // The OpenAPI document describes the series body with its own schema.
  const json api = body_of(c.Get("/v1/openapi.json"));
  CHECK(api["paths"]["/v1/series"]["post"]["requestBody"]["content"]["application/json"]["schema"]
           ["$ref"] == "#/components/schemas/SeriesSpec");
  const json& series_schema = api["components"]["schemas"]["SeriesSpec"];
  CHECK(series_schema["properties"]["normal_stresses_kPa"]["minItems"] == 3);
  CHECK_FALSE(series_schema["properties"]["test"]["properties"].contains("normal_stress_kPa"));
}

TEST_CASE("series: a failing job fails the series, names the job, and cancels the others") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine, 1);
  cfg.jobs.runner = failing_at_300(engine);
  TestServer srv(dir.file("jobs.db"), cfg);
  auto c = srv.client();
  const std::string id = submit_series(c)["id"];
  // 100 kPa runs first and waits; 300 fails as soon as it runs.
  REQUIRE(eventually([&] { return engine.started == 1; }));
  engine.release = true;
  REQUIRE(eventually([&] { return series_is(c, id, "failed"); }));
  const json doc = series(c, id);
  CHECK(doc["error"]["normal_stress_kPa"] == 300.0);
  CHECK(doc["error"]["job_id"] == doc["jobs"][1]["id"]);
  CHECK(doc["error"]["problem"]["type"] == "/problems/numerical-instability");
  CHECK(doc["jobs"][0]["status"] == "succeeded");
  CHECK(doc["jobs"][1]["status"] == "failed");
  REQUIRE(eventually([&] { return series(c, id)["jobs"][2]["status"] == "cancelled"; }));
  CHECK(series(c, id)["status"] == "failed");  // failed wins over cancelled
  CHECK(series(c, id)["envelope"].is_null());
  CHECK(problem_of(c.Get("/v1/series/" + id + "/envelope")) == "/problems/no-envelope");
}

TEST_CASE("series: cancel and delete act on every job, and a series job is not deleted alone") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1));
  auto c = srv.client();
  const json doc = submit_series(c);
  const std::string id = doc["id"];
  REQUIRE(eventually([&] { return series_is(c, id, "running"); }));
  CHECK(c.Delete("/v1/series/" + id)->status == 409);
  CHECK(problem_of(c.Delete("/v1/jobs/" + doc["jobs"][2]["id"].get<std::string>())) ==
        "/problems/in-series");
  const auto r = c.Post("/v1/series/" + id + "/cancel", "", "application/json");
  CHECK(r->status == 202);
  REQUIRE(eventually([&] {
    const json s = series(c, id);
    for (const json& j : s["jobs"])
      if (j["status"] != "cancelled") return false;
    return s["status"] == "cancelled";
  }));
  CHECK(engine.cancelled == 1);  // the running one was stopped, the queued ones never ran
  CHECK(problem_of(c.Post("/v1/series/" + id + "/cancel", "", "application/json")) ==
        "/problems/already-finished");
  CHECK(c.Delete("/v1/series/" + id)->status == 204);
  CHECK(c.Get("/v1/series/" + id)->status == 404);
  for (const json& j : doc["jobs"])
    CHECK(c.Get("/v1/jobs/" + j["id"].get<std::string>())->status == 404);
  CHECK(rows(dir.file("jobs.db"), "SELECT count(*) FROM jobs") == 0);
  CHECK(c.Delete("/v1/series/" + id)->status == 404);
  engine.release = true;
}

TEST_CASE("series: Idempotency-Key replays, another body is 409, a full queue stores nothing") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine, 1, 4));
  auto c = srv.client();
  const httplib::Headers key = {{"Idempotency-Key", "lab-7-envelope"}};
  const auto a = c.Post("/v1/series", key, kTinySeries, "application/json");
  REQUIRE(a);
  CHECK(a->status == 201);
  // The same series with the stresses in another order is the same request.
  const std::string same = series_body({100, 300, 500});
  const auto b = c.Post("/v1/series", key, same, "application/json");
  CHECK(b->status == 200);
  CHECK(b->get_header_value("Idempotent-Replayed") == "true");
  CHECK(json::parse(b->body)["id"] == json::parse(a->body)["id"]);
  const std::string other = series_body({100, 200, 500});
  CHECK(problem_of(c.Post("/v1/series", key, other, "application/json")) ==
        "/problems/idempotency-conflict");
  CHECK(rows(dir.file("jobs.db"), "SELECT count(*) FROM series") == 1);
  // Three jobs are taken (one running, two queued); a second series of three does not fit
  // in a queue of four.
  const auto full = c.Post("/v1/series", other, "application/json");
  CHECK(full->status == 429);
  CHECK(full->has_header("Retry-After"));
  CHECK(rows(dir.file("jobs.db"), "SELECT count(*) FROM series") == 1);
  CHECK(rows(dir.file("jobs.db"), "SELECT count(*) FROM jobs") == 3);
  engine.release = true;
}

TEST_CASE("series: history newest first, by status, with a cursor, and a restart keeps all") {
  TempDir dir;
  ScriptedEngine engine;
  engine.release = true;
  std::vector<std::string> ids;
  {
    TestServer srv(dir.file("jobs.db"), scripted(engine, 2));
    auto c = srv.client();
    for (int k = 0; k < 3; ++k) ids.push_back(submit_series(c)["id"]);
    for (const std::string& id : ids)
      REQUIRE(eventually([&] { return series_is(c, id, "succeeded"); }));
  }
  TestServer srv(dir.file("jobs.db"), scripted(engine, 2));
  auto c = srv.client();
  const json page1 = body_of(c.Get("/v1/series?limit=2"));
  REQUIRE(page1["series"].size() == 2);
  CHECK(page1["series"][0]["id"] == ids[2]);
  CHECK(page1["series"][0]["envelope"]["peak"]["phi_deg"].is_number());
  CHECK_FALSE(page1["series"][0].contains("request"));
  const json page2 =
      body_of(c.Get("/v1/series?limit=2&cursor=" + page1["next_cursor"].get<std::string>()));
  REQUIRE(page2["series"].size() == 1);
  CHECK(page2["series"][0]["id"] == ids[0]);
  CHECK(page2["next_cursor"].is_null());
  CHECK(body_of(c.Get("/v1/series?status=succeeded"))["series"].size() == 3);
  CHECK(body_of(c.Get("/v1/series?status=failed"))["series"].empty());
  CHECK(body_of(c.Get("/v1/series?label=preset%20D"))["series"].size() == 3);
  CHECK(c.Get("/v1/series?status=done")->status == 400);
  CHECK(c.Get("/v1/series?cursor=nonsense")->status == 400);
}
