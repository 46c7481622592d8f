// The plot and page routes against the real service: plots listed and served as SVG for a
// succeeded job only, the pages and their assets open without the token (they hold no data)
// while the API keeps asking for it, nothing in the pages fetched from outside.
#include "server/pages.hpp"
#include "support.hpp"
#include "support/xml_check.hpp"

using namespace shearbox;
using namespace shearbox::test;

TEST_CASE("a succeeded job lists its plots and serves each as SVG, others are 404 or 409") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  auto c = srv.client();
  const std::string id = submit(c);
  REQUIRE(eventually([&] { return has_status(c, id, "running"); }));
  auto early = c.Get("/v1/jobs/" + id + "/plots");
  REQUIRE(early);
  CHECK(early->status == 409);
  engine.release = true;
  REQUIRE(eventually([&] { return has_status(c, id, "succeeded"); }));
  CHECK(status(c, id)["links"]["plots"] == "/v1/jobs/" + id + "/plots");

  auto list = c.Get("/v1/jobs/" + id + "/plots");
  REQUIRE(list);
  REQUIRE(list->status == 200);
  const json plots = json::parse(list->body)["plots"];
  // The scripted result has a stress ratio but no vertical displacement, normal stress, energy
  // terms, field grids or fabric: only the stress-ratio plot exists.
  REQUIRE(plots.size() == 1);
  CHECK(plots[0]["name"] == "stress_ratio");
  const std::string link = plots[0]["link"];
  CHECK(link == "/v1/jobs/" + id + "/plots/stress_ratio.svg");
  auto svg = c.Get(link);
  REQUIRE(svg);
  CHECK(svg->status == 200);
  CHECK(svg->get_header_value("Content-Type").rfind("image/svg+xml", 0) == 0);
  CHECK(svg->get_header_value("Content-Security-Policy").find("default-src 'none'") !=
        std::string::npos);
  CHECK(xml_problem(svg->body) == "");
  CHECK(svg->body.find("data-series=\"stress_ratio\"") != std::string::npos);

  for (const char* name : {"energy", "field_e12_0", "nothing", "stress_ratio.svg"}) {
    auto r = c.Get("/v1/jobs/" + id + "/plots/" + name + ".svg");
    REQUIRE(r);
    CHECK_MESSAGE(r->status == 404, name);
  }
  auto unknown = c.Get("/v1/jobs/0123456789abcdef/plots/stress_ratio.svg");
  REQUIRE(unknown);
  CHECK(unknown->status == 404);
  // The metrics label the route by its template, suffix and all.
  auto metrics = c.Get("/metrics");
  REQUIRE(metrics);
  CHECK(metrics->body.find("route=\"/v1/jobs/{id}/plots/{name}.svg\"") != std::string::npos);
}

TEST_CASE("the pages open without the token, the API behind them still wants it") {
  TempDir dir;
  ScriptedEngine engine;
  server::ServiceConfig cfg = scripted(engine);
  cfg.token = "s3cret";
  TestServer srv(dir.file("jobs.db"), cfg);
  auto c = srv.client();
  for (const char* path :
       {"/", "/submit", "/jobs/0123456789abcdef", "/series", "/series/0123456789abcdef"}) {
    auto r = c.Get(path);
    REQUIRE(r);
    CHECK_MESSAGE(r->status == 200, path);
    CHECK(r->get_header_value("Content-Type").rfind("text/html", 0) == 0);
    CHECK(r->body.find("<script src=\"/pages/app.js\"") != std::string::npos);
    CHECK(r->get_header_value("Content-Security-Policy").find("script-src 'self'") !=
          std::string::npos);
  }
  auto js = c.Get("/pages/app.js");
  REQUIRE(js);
  CHECK(js->status == 200);
  CHECK(js->get_header_value("Content-Type").rfind("text/javascript", 0) == 0);
  const std::string etag = js->get_header_value("ETag");
  CHECK_FALSE(etag.empty());
  auto again = c.Get("/pages/app.js", {{"If-None-Match", etag}});
  REQUIRE(again);
  CHECK(again->status == 304);
  auto css = c.Get("/pages/style.css");
  REQUIRE(css);
  CHECK(css->status == 200);
  auto series_js = c.Get("/pages/series.js");
  REQUIRE(series_js);
  CHECK(series_js->status == 200);
  auto missing = c.Get("/pages/shell.html");  // the shell only under its page paths
  REQUIRE(missing);
  CHECK(missing->status == 404);
  for (const char* path :
       {"/v1/jobs", "/v1/presets", "/v1/jobs/0123456789abcdef/plots",
        "/v1/series/0123456789abcdef/plots/envelope.svg", "/metrics", "/pagesx"}) {
    auto r = c.Get(path);
    REQUIRE(r);
    CHECK_MESSAGE(r->status == 401, path);
  }
  auto post = c.Post("/", "{}", "application/json");  // open for GET only
  REQUIRE(post);
  CHECK(post->status == 405);
}

TEST_CASE("the pages fetch nothing from outside and write user text as text") {
  REQUIRE(server::page_assets().size() == 4);  // shell.html, app.js, series.js, style.css
  for (const server::PageAsset& a : server::page_assets()) {
    CAPTURE(a.name);
    CHECK(a.body.find("http://") == std::string_view::npos);
    CHECK(a.body.find("https://") == std::string_view::npos);
    CHECK(a.body.find("//cdn") == std::string_view::npos);
    // No markup is built from strings: no innerHTML, outerHTML, insertAdjacentHTML or write().
    for (const char* sink : {"innerHTML", "outerHTML", "insertAdjacentHTML", "document.write"})
      CHECK(a.body.find(sink) == std::string_view::npos);
  }
}

TEST_CASE("the OpenAPI document lists the plot and page routes with their media types") {
  TempDir dir;
  ScriptedEngine engine;
  TestServer srv(dir.file("jobs.db"), scripted(engine));
  const json doc = srv.service().openapi();
  const json& svg = doc["paths"]["/v1/jobs/{id}/plots/{name}.svg"]["get"];
  CHECK(svg["responses"]["200"]["content"].contains("image/svg+xml"));
  CHECK(doc["paths"]["/v1/jobs/{id}/plots"]["get"]["operationId"] == "listPlots");
  CHECK(doc["paths"]["/"]["get"]["responses"]["200"]["content"].contains("text/html"));
  CHECK(doc["paths"]["/"]["get"]["security"] == json::array());
}
