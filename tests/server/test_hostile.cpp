// Hostile HTTP input (issue 7): every malformed, oversized or malicious request gets a 4xx
// problem document, never a 5xx, changes nothing, and the server serves normally afterwards.
#include <string>
#include <vector>

#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

bool is_problem_4xx(const httplib::Result& r) {
  if (!r) return false;
  CHECK_MESSAGE(r->status >= 400, r->status);
  CHECK_MESSAGE(r->status < 500, r->status, " ", r->body.substr(0, 200));
  CHECK(r->get_header_value("Content-Type").find("application/problem+json") != std::string::npos);
  const json doc = json::parse(r->body, nullptr, false);
  CHECK_FALSE(doc.is_discarded());
  CHECK(doc.contains("type"));
  // at(), not value("status", 0): GCC 12 at -O3 sees a null dereference in value()'s inlined
  // body when this file is unity-built with the others (a false positive of -Wnull-dereference).
  CHECK((doc.contains("status") && doc.at("status") == r->status));
  return r->status >= 400 && r->status < 500;
}

}  // namespace

TEST_CASE("hostile bodies: truncated, wrong types, huge numbers, NaN, deep nesting, bad UTF-8") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::vector<std::string> bodies = {
      "{",
      R"({"preset":"D","test":{"normal_stress_kPa":)",
      "[1,2,3]",
      "\"D\"",
      "null",
      "42",
      R"({"preset":7})",
      R"({"preset":"D","seed":-1})",
      R"({"preset":"D","seed":1.5})",
      R"({"test":{"normal_stress_kPa":1e400}})",
      R"({"test":{"normal_stress_kPa":-1e308}})",
      R"({"test":{"normal_stress_kPa":NaN}})",
      R"({"test":{"normal_stress_kPa":Infinity}})",
      R"({"test":{"normal_stress_kPa":"100"}})",
      R"({"test":{"normal_stress_kPa":[100]}})",
      R"({"test":null})",
      R"({"test":{"normal_stress_kPa":{"$gt":0}}})",
      R"({"analysis":{"snapshots_mm":[1,"x",null]}})",
      R"({"analysis":{"snapshots_mm":{}}})",
      R"({"analysis":{"window":"yes"}})",
      std::string(100000, '[') + std::string(100000, ']'),
      "{\"label\":\"\xff\xfe\xc3\x28\"}",
      "{\"preset\":\"D\xc0\xaf\"}",
      std::string("{\"label\":\"a\0b\"}", 15),
  };
  for (const std::string& b : bodies) {
    INFO("body: ", b.substr(0, 60));
    CHECK(is_problem_4xx(c.Post("/v1/jobs", b, "application/json")));
  }
  // The SQL-looking label is only a string: the job is stored with it, nothing else happens.
  json sql = small_preset_d();
  sql["label"] = "x'); DROP TABLE jobs; --";
  auto r = c.Post("/v1/jobs", sql.dump(), "application/json");
  REQUIRE(r);
  CHECK(r->status == 201);
  const json history = body_of(c.Get("/v1/jobs"));
  REQUIRE(history["jobs"].size() == 1);
  CHECK(engine.started <= 1);  // only the one valid job can have reached a worker
  engine.release = true;
  CHECK(c.Get("/v1/health")->status == 200);
}

TEST_CASE("hostile series bodies: bad stress lists, a stress twice, a job spec's errors are 4xx") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string box = "\"specimen\":" + small_preset_d()["specimen"].dump();
  const std::vector<std::string> bodies = {
      "",
      "{",
      "[100,300,500]",
      R"({"preset":"D"})",
      R"({"preset":"D","normal_stresses_kPa":null})",
      R"({"preset":"D","normal_stresses_kPa":"100,300,500"})",
      R"({"preset":"D","normal_stresses_kPa":{"0":100}})",
      R"({"preset":"D","normal_stresses_kPa":[]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300]})",
      R"({"preset":"D","normal_stresses_kPa":[1,2,3,4,5,6,7,8,9,10,11]})",
      R"({"preset":"D","normal_stresses_kPa":[100,100,100]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,1e400]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,-500]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,NaN]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,null]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,[500]]})",
      R"({"preset":"D","normal_stresses_kPa":[100,300,99999999]})",
      R"({"preset":"Z","normal_stresses_kPa":[100,300,500]})",
      R"({"preset":"D","test":{"normal_stress_kPa":100},"normal_stresses_kPa":[100,300,500]})",
      R"({"preset":"D","label":7,"normal_stresses_kPa":[100,300,500]})",
      R"({"preset":"D","series":1,"normal_stresses_kPa":[100,300,500]})",
      // Each stress is a job: a box too large for the particle limit fails at every one.
      R"({"preset":"D","specimen":{"box_length_mm":2000},"normal_stresses_kPa":[100,300,500]})",
      "{" + box + R"(,"normal_stresses_kPa":[100,300,500],"normal_stresses_kPa":[1]})",
      std::string(50000, '[') + std::string(50000, ']'),
  };
  for (const std::string& b : bodies) {
    INFO("body: ", b.substr(0, 80));
    CHECK(is_problem_4xx(c.Post("/v1/series", b, "application/json")));
  }
  CHECK(body_of(c.Get("/v1/series"))["series"].empty());
  CHECK(body_of(c.Get("/v1/jobs"))["jobs"].empty());
  CHECK(engine.started == 0);
  for (const char* path :
       {"/v1/series/..%2F..%2Fetc", "/v1/series/0123456789ABCDEF", "/v1/series/x'%20OR%201=1",
        "/v1/series/0123456789abcdef/envelope", "/v1/series/0123456789abcdef/export"})
    CHECK_MESSAGE(is_problem_4xx(c.Get(path)), path);
  engine.release = true;
  CHECK(c.Get("/v1/health")->status == 200);
}

TEST_CASE("hostile ids and filters: path traversal and SQL injection are 4xx, nothing leaks") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  const std::vector<std::string> paths = {
      "/v1/jobs/..%2F..%2Fetc%2Fpasswd",
      "/v1/jobs/../../etc/passwd",
      "/v1/jobs/%2e%2e%2f%2e%2e%2fshearbox.db",
      "/v1/jobs/' OR '1'='1",
      "/v1/jobs/1%27%20OR%20%271%27%3D%271",
      "/v1/jobs/0123456789abcdef'--",
      "/v1/jobs/" + id + "/fields/-1",
      "/v1/jobs/" + id + "/fields/99999999999999999999",
      "/v1/jobs/" + id + "/fields/../../x",
      "/v1/jobs?status=succeeded'%20OR%201=1--",
      "/v1/jobs?status=%00",
      "/v1/jobs?limit=-5",
      "/v1/jobs?limit=1e9",
      "/v1/jobs?limit=abc",
      "/v1/jobs?cursor=%27%3B%20DROP%20TABLE%20jobs%3B--",
      "/v1/jobs?created_after=yesterday",
      "/v1/jobs?created_before=2026-13-45T99:99:99Z",
      "/v1/jobs?wait_s=1",
      "/v1/presets/..%2F..%2Fetc%2Fpasswd",
      "/v1/presets/D'--",
      "/v1/jobs/" + id + "?wait_s=-1",
      "/v1/jobs/" + id + "?wait_s=1e12",
  };
  for (const std::string& p : paths) {
    INFO("path: ", p);
    auto r = c.Get(p);
    REQUIRE(r);
    // A filter the server does not know may be ignored (200) but never crash or leak: all that
    // is asserted is a 2xx JSON document or a 4xx problem document.
    if (r->status < 300) {
      CHECK_FALSE(json::parse(r->body, nullptr, false).is_discarded());
    } else {
      CHECK(is_problem_4xx(r));
    }
    CHECK(r->body.find("root:") == std::string::npos);
    CHECK(r->body.find("SQLITE") == std::string::npos);
  }
  // The one job is still there, untouched.
  CHECK(body_of(c.Get("/v1/jobs"))["jobs"].size() == 1);
  engine.release = true;
  CHECK(c.Get("/v1/health")->status == 200);
}

TEST_CASE("a 64 MiB body is refused with 413 before it is read, and the server goes on") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string huge(64u << 20, ' ');
  auto r = c.Post("/v1/jobs", huge, "application/json");
  if (r) {  // the server may close the connection after answering before the body is sent
    CHECK(r->status == 413);
  }
  auto c2 = srv.client();
  CHECK(c2.Get("/v1/health")->status == 200);
  CHECK(body_of(c2.Get("/v1/jobs"))["jobs"].empty());
}
