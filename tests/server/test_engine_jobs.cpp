// The service with the real engine (run_job) on a small scene (kEngineSpec): the whole life cycle
// with every result route, cancelling a running engine, and a restart with a job running. The
// cases share one database and run in order in one process (ctest runs this binary whole), so the
// suite pays for only a few engine runs.
#include <set>

#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

int stage_rank(const json& stage) {
  if (stage.is_null()) return -1;
  const std::vector<std::string> order = {"generating", "consolidating", "shearing", "analysing"};
  const auto it = std::find(order.begin(), order.end(), stage.get<std::string>());
  REQUIRE(it != order.end());
  return static_cast<int>(it - order.begin());
}

int status_rank(const std::string& s) { return s == "queued" ? 0 : s == "running" ? 1 : 2; }

// A smaller scene than kTinySpec: 346 disks instead of 606 (a fraction of a second in Release on
// the 2-core EPYC with the present engine), and it still produces every result section (bands,
// fields with a snapshot, columns). These cases run it about three times, under TSan too, where it
// is ~30x slower than Release.
const std::string kEngineSpec = small_preset_d(0.3, kTinyBox).dump();

struct Shared {
  TempDir dir;
  std::unique_ptr<TestServer> server;
  std::string succeeded_id;

  TestServer& start() {
    server::ServiceConfig cfg;
    cfg.jobs.workers = 1;
    server = std::make_unique<TestServer>(dir.file("engine.db"), cfg);
    return *server;
  }
};

Shared& shared() {
  static Shared s;
  return s;
}

}  // namespace

TEST_CASE("life cycle with the engine: monotone progress, every result route, history") {
  TestServer& srv = shared().start();
  auto c = srv.client();
  const auto created = c.Post("/v1/jobs", kEngineSpec, "application/json");
  REQUIRE(created);
  REQUIRE(created->status == 201);
  const json first = json::parse(created->body);
  CHECK(first["status"] == "queued");
  const std::string id = first["id"];
  CHECK(created->get_header_value("Location") == "/v1/jobs/" + id);

  // Watch it run: status and (stage, fraction) never go back.
  std::set<std::string> statuses, stages;
  int last_status = 0, last_stage = -1;
  double last_fraction = 0.0;
  REQUIRE(eventually(
      [&] {
        const json s = status(c, id);
        const std::string st = s["status"];
        statuses.insert(st);
        CHECK(status_rank(st) >= last_status);
        last_status = status_rank(st);
        const json& p = s["progress"];
        if (st == "running" && !p["stage"].is_null()) {
          stages.insert(p["stage"].get<std::string>());
          const int rank = stage_rank(p["stage"]);
          const double f = p["fraction"];
          CHECK(rank >= last_stage);
          if (rank == last_stage) CHECK(f >= last_fraction);
          CHECK(f >= 0.0);
          CHECK(f <= 1.0);
          if (rank == 2) CHECK(p["displacement_mm"].get<double>() <= 0.3 + 1e-12);
          last_stage = rank;
          last_fraction = f;
        }
        return is_terminal_status(st);
      },
      std::chrono::seconds(300)));
  const json done = status(c, id);
  REQUIRE_MESSAGE(done["status"] == "succeeded", done.dump());
  CHECK(statuses.count("running") == 1);
  CHECK(stages.count("shearing") == 1);
  CHECK(done["summary"]["peak_phi_ds_deg"].is_number());
  CHECK(done["summary"]["peak_displacement_mm"].is_number());
  shared().succeeded_id = id;
  const std::string base = "/v1/jobs/" + id;

  // Curves: JSON columns with units, the same as CSV with a header row naming the units.
  const json curves = body_of(c.Get(base + "/curves"));
  CHECK(curves["units"]["displacement_mm"] == "mm");
  CHECK(curves["units"]["shear_stress_kPa"] == "kPa");
  const std::size_t rows = curves["columns"]["displacement_mm"].size();
  CHECK(rows >= 3);
  const auto csv = c.Get(base + "/curves", {{"Accept", "text/csv"}});
  CHECK(csv->status == 200);
  const std::string header = csv->body.substr(0, csv->body.find('\n'));
  CHECK(header.rfind("displacement_mm,stress_ratio", 0) == 0);
  CHECK(header.find("shear_stress_kPa") != std::string::npos);
  CHECK(header.find("vertical_displacement_mm") != std::string::npos);
  CHECK(static_cast<std::size_t>(std::count(csv->body.begin(), csv->body.end(), '\n')) == rows + 1);
  const auto two = c.Get(base + "/curves?format=csv&columns=displacement_mm,shear_stress_kPa");
  CHECK(two->body.substr(0, two->body.find('\n')) == "displacement_mm,shear_stress_kPa");

  // Parameters, each with its unit; the peak ones with where they were taken.
  const json params = body_of(c.Get(base + "/parameters"))["parameters"];
  CHECK(params["peak_phi_ds_deg"]["unit"] == "deg");
  CHECK(params["peak_phi_ds_deg"]["value"] == done["summary"]["peak_phi_ds_deg"]);
  CHECK(params["peak_phi_ds_deg"]["displacement_mm"] == params["peak_displacement_mm"]["value"]);
  CHECK(params["particle_count"]["value"].get<int>() > 0);
  // A critical state in every succeeded result, said where it comes from.
  CHECK(params["critical_phi_ds_deg"]["value"].is_number());
  CHECK(params["critical_phi_ds_deg"]["from_displacement_mm"] ==
        params["critical_from_mm"]["value"]);
  CHECK(params["critical_source"]["value"] == done["summary"]["critical_source"]);
  CHECK(done["summary"]["critical_phi_ds_deg"].is_number());

  // Bands, fields, columns: served when the analysis computed them, "not computed" otherwise.
  for (const char* section : {"/bands", "/fields", "/columns"}) {
    const auto r = c.Get(base + section);
    REQUIRE(r);
    CAPTURE(section);
    if (r->status == 404) {
      CHECK(json::parse(r->body)["type"] == "/problems/not-computed");
    } else {
      CHECK(r->status == 200);
    }
  }
  const auto fields = c.Get(base + "/fields");
  if (fields->status == 200) {
    // The parsed document must outlive the loop (a range-for over a temporary's member would
    // read freed memory in C++20: found by TSan).
    const json listing = json::parse(fields->body);
    REQUIRE(listing["snapshots"].size() > 0);
    for (const json& s : listing["snapshots"])
      CHECK(c.Get(s["link"].get<std::string>())->status == 200);
  }

  const json history = body_of(c.Get("/v1/jobs?status=succeeded&preset=D"));
  REQUIRE(history["jobs"].size() == 1);
  CHECK(history["jobs"][0]["id"] == id);
  CHECK(body_of(c.Get("/v1/jobs?preset=A"))["jobs"].empty());
}

// kTinySpec's scene with ten times kEngineSpec's shear: a run long enough that a cancel sent
// once it is seen running still finds it running on a loaded machine; kEngineSpec itself now
// runs in a fraction of a second, and one CI run saw the second job end before its cancel.
const std::string kLongEngineSpec = small_preset_d(3.0).dump();

TEST_CASE("cancelling a running engine frees the worker for the next job") {
  TestServer& srv = *shared().server;
  auto c = srv.client();
  const std::string a = submit(c, kLongEngineSpec), b = submit(c, kLongEngineSpec);
  REQUIRE(eventually([&] { return has_status(c, a, "running"); }, std::chrono::seconds(60)));
  CHECK(has_status(c, b, "queued"));
  const auto r = c.Post("/v1/jobs/" + a + "/cancel", "", "application/json");
  CHECK(r->status == 202);
  REQUIRE(eventually([&] { return has_status(c, a, "cancelled"); }, std::chrono::seconds(60)));
  // The only worker takes the next job: the engine stopped.
  REQUIRE(eventually([&] { return !has_status(c, b, "queued"); }, std::chrono::seconds(60)));
  CHECK(c.Post("/v1/jobs/" + b + "/cancel", "", "application/json")->status == 202);
  REQUIRE(eventually([&] { return has_status(c, b, "cancelled"); }, std::chrono::seconds(60)));
  CHECK(status(c, a)["summary"].is_null());
  CHECK(c.Get("/v1/jobs/" + a + "/curves")->status == 409);
}

TEST_CASE("restart with a job running: results intact, the job runs again to success") {
  std::string interrupted;
  {
    TestServer& srv = *shared().server;
    auto c = srv.client();
    interrupted = submit(c, kEngineSpec);
    REQUIRE(eventually([&] { return status(c, interrupted)["progress"]["stage"].is_string(); },
                       std::chrono::seconds(60)));
    srv.stop();
  }
  TestServer& srv = shared().start();
  auto c = srv.client();
  const std::string& old = shared().succeeded_id;
  REQUIRE_FALSE(old.empty());
  const json before = status(c, old);
  CHECK(before["status"] == "succeeded");
  CHECK(c.Get("/v1/jobs/" + old + "/curves?format=csv")->status == 200);
  CHECK(c.Get("/v1/jobs/" + old + "/parameters")->status == 200);
  REQUIRE(eventually([&] { return is_terminal_status(status(c, interrupted)["status"]); },
                     std::chrono::seconds(300)));
  const json again = status(c, interrupted);
  CHECK(again["status"] == "succeeded");
  CHECK(again["attempt"] == 2);
  CHECK(c.Get("/v1/jobs/" + interrupted + "/curves")->status == 200);
  shared().server.reset();
}
