// The storage suite: the Store interface (store.hpp) as the job manager and the routes use it,
// run against both back ends (ctest runs it twice: "sqlite/store: ..." and "postgresql/...", the
// latter on the throw-away cluster of scripts/pg-test-cluster; store_backend.hpp). Cases named
// "postgresql: ..." are PostgreSQL's own (its migration lock) and run only there.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "server/migrations.hpp"
#include "server/pg_store.hpp"
#include "server/postgres.hpp"
#include "store_backend.hpp"

using namespace shearbox;
using namespace shearbox::server;
using namespace shearbox::test;
using json = nlohmann::json;

namespace {

constexpr const char* kT0 = "2026-01-01T00:00:00.000Z";

// "2026-01-0<day>T00:00:00.000Z", day 1..9.
std::string day(int d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "2026-01-%02dT00:00:00.000Z", d);
  return buf;
}

std::string hex_id(int k) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016d", k);
  return buf;
}

SeriesRow series(const std::string& id, const std::string& label = "x",
                 const std::string& created = kT0) {
  SeriesRow r;
  r.id = id;
  r.label = label;
  r.request_json = "{}";
  r.created = created;
  return r;
}

JobRow job(int k, const std::string& created = kT0) {
  JobRow r;
  r.id = hex_id(k);
  r.status = "queued";
  r.preset = "D";
  r.label = "lab";
  r.request_json = json{{"test", {{"normal_stress_kPa", 100.0 * (k + 1)}}}}.dump();
  r.created = r.updated = created;
  return r;
}

// What a succeeded job of the scripted engine stores: enough for the envelope.
std::vector<std::pair<std::string, std::string>> sections(double phi) {
  const json parameters = {{"peak_phi_ds_deg", phi},      {"peak_shear_stress_kPa", 58.9},
                           {"peak_displacement_mm", 0.2}, {"critical_phi_ds_deg", phi - 6.0},
                           {"critical_from_mm", 0.1},     {"critical_source", "end_of_test"}};
  return {{"parameters", parameters.dump()}, {"curves", R"({"columns":{}})"}};
}

constexpr const char* kNode = "test-node";

// Claims the next job, which must be `id`, and starts it: the lease its writes are fenced by.
JobLease run(Store& store, const std::string& id, const char* node = kNode, double lease_s = 60.0) {
  const std::optional<JobRow> row = store.claim(node, lease_s);
  REQUIRE(row);
  REQUIRE(row->id == id);
  CHECK(row->lease_node == node);
  const JobLease lease{node, row->lease_token};
  REQUIRE(store.mark_running(id, lease, kT0));
  return lease;
}

}  // namespace

TEST_CASE("store: an empty database is migrated to the latest version, once") {
  TestDatabase db;
  {
    const auto store = db.open();
    CHECK(store->schema_version() == latest_schema_version());
    CHECK(std::string(store->kind()) == (db.postgresql() ? "postgresql" : "sqlite"));
    CHECK(store->ping());
    store->insert(job(1));
  }
  const auto again = db.open();  // a second start: nothing to apply, the rows kept
  CHECK(again->schema_version() == latest_schema_version());
  CHECK(again->get(hex_id(1)).has_value());
}

TEST_CASE("store: a job row reads back as it was written, doubles to the last bit") {
  TestDatabase db;
  const auto store = db.open();
  JobRow r = job(7);
  r.idempotency_key = "key-7";
  r.body_hash = "00ff";
  r.preset.reset();
  store->insert(r);
  const std::optional<JobRow> got = store->get(r.id);
  REQUIRE(got);
  CHECK(got->seq > 0);
  CHECK(got->id == r.id);
  CHECK(got->status == "queued");
  CHECK_FALSE(got->preset.has_value());
  CHECK(got->label == "lab");
  CHECK(got->request_json == r.request_json);
  CHECK(got->idempotency_key == "key-7");
  CHECK(got->body_hash == "00ff");
  CHECK(got->attempt == 1);
  CHECK_FALSE(got->stage.has_value());
  CHECK_FALSE(got->fraction.has_value());
  CHECK(got->created == kT0);
  CHECK_FALSE(got->started.has_value());
  CHECK_FALSE(got->series_id.has_value());
  CHECK_FALSE(store->get(hex_id(8)).has_value());

  const JobLease lease = run(*store, r.id);
  const double third = 1.0 / 3.0, tiny = 4.9e-324, big = 1.7976931348623157e308;
  store->update_progress(r.id, lease, Stage::shearing, third, tiny, big,
                         "2026-01-01T00:00:02.000Z");
  const JobRow p = *store->get(r.id);
  CHECK(p.stage == "shearing");
  CHECK(p.fraction == third);  // exact: the same double, not a rounded one
  CHECK(p.displacement_mm == tiny);
  CHECK(p.eta_s == big);
  store->update_progress(r.id, lease, Stage::shearing, 0.5, 0.1, std::nullopt, kT0);
  CHECK_FALSE(store->get(r.id)->eta_s.has_value());
  CHECK(store->get(r.id)->lease_node == kNode);
}

TEST_CASE("store: queued -> running -> succeeded stores every section in one step") {
  TestDatabase db;
  const auto store = db.open();
  store->insert(job(1));
  const std::optional<JobRow> claimed = store->claim(kNode, 60.0);
  REQUIRE(claimed);
  CHECK_FALSE(store->claim(kNode, 60.0).has_value());  // the only job is leased
  const JobLease lease{kNode, claimed->lease_token};
  CHECK(store->mark_running(hex_id(1), lease, "2026-01-01T00:00:01.000Z"));
  CHECK_FALSE(store->mark_running(hex_id(1), lease, "2026-01-01T00:00:02.000Z"));  // running now
  CHECK_FALSE(store->result(hex_id(1), "parameters").has_value());
  CHECK(store->finish_succeeded(hex_id(1), lease, R"({"peak_phi_ds_deg":30})", sections(30.0),
                                "2026-01-01T00:00:03.000Z"));
  const JobRow r = *store->get(hex_id(1));
  CHECK(r.status == "succeeded");
  CHECK(r.started == "2026-01-01T00:00:01.000Z");
  CHECK(r.finished == "2026-01-01T00:00:03.000Z");
  CHECK(r.summary_json == R"({"peak_phi_ds_deg":30})");
  CHECK(r.fraction == 1.0);
  CHECK(r.stage == "analysing");
  CHECK(json::parse(*store->result(hex_id(1), "parameters"))["peak_phi_ds_deg"] == 30.0);
  CHECK(store->result(hex_id(1), "curves") == R"({"columns":{}})");
  CHECK_FALSE(store->result(hex_id(1), "bands").has_value());
  CHECK(store->request_cancel(hex_id(1), kT0) == Store::CancelRequest::finished);
  CHECK(store->get(hex_id(1))->status == "succeeded");
  CHECK_FALSE(store->finish_failed(hex_id(1), lease, "{}", kT0));  // ended: a second end is refused
  CHECK(store->get(hex_id(1))->status == "succeeded");
}

TEST_CASE("store: failed and cancelled end a job, cancelling twice or an unknown job is refused") {
  TestDatabase db;
  const auto store = db.open();
  store->insert(job(1));
  store->insert(job(2));
  store->insert(job(3));
  const JobLease one = run(*store, hex_id(1));
  CHECK(store->finish_failed(hex_id(1), one, R"({"type":"/problems/numerical-instability"})", kT0));
  CHECK(store->get(hex_id(1))->status == "failed");
  CHECK(store->get(hex_id(1))->error_json == R"({"type":"/problems/numerical-instability"})");
  CHECK(store->request_cancel(hex_id(2), kT0) == Store::CancelRequest::cancelled);  // queued
  CHECK(store->request_cancel(hex_id(2), kT0) == Store::CancelRequest::finished);
  const JobLease three = run(*store, hex_id(3));
  CHECK(store->request_cancel(hex_id(3), kT0) == Store::CancelRequest::requested);  // running
  CHECK(store->get(hex_id(3))->cancel_requested);
  const LeaseState seen = store->renew(hex_id(3), three, 60.0);  // what its node learns
  CHECK(seen.held);
  CHECK(seen.cancel_requested);
  CHECK(store->finish_cancelled(hex_id(3), three, kT0));
  CHECK_FALSE(store->mark_running(hex_id(3), three, kT0));
  CHECK_FALSE(store->renew(hex_id(3), three, 60.0).held);  // ended: nothing to hold
  CHECK(store->request_cancel(hex_id(9), kT0) == Store::CancelRequest::not_found);
  const auto counts = store->counts_by_status();
  CHECK(counts.at("failed") == 1);
  CHECK(counts.at("cancelled") == 2);
  CHECK(counts.count("queued") == 0);
}

TEST_CASE("store: release and start-up recovery put running jobs back with attempt + 1") {
  TestDatabase db;
  const auto store = db.open();
  for (int k = 1; k <= 4; ++k) store->insert(job(k));
  const JobLease one = run(*store, hex_id(1));
  const JobLease two = run(*store, hex_id(2));
  store->update_progress(hex_id(2), two, Stage::consolidating, 0.5, 0.0, 3.0, kT0);
  CHECK(store->release(hex_id(1), one, kT0));        // a graceful shutdown
  CHECK_FALSE(store->release(hex_id(1), one, kT0));  // released: the lease is gone
  CHECK(store->get(hex_id(1))->status == "queued");
  CHECK(store->get(hex_id(1))->attempt == 2);
  // Claimed again and given back before it started: freed, the attempt unchanged.
  const std::optional<JobRow> again = store->claim(kNode, 60.0);
  REQUIRE(again);
  CHECK(again->id == hex_id(1));
  CHECK(again->lease_token > one.token);
  CHECK(store->release(hex_id(1), {kNode, again->lease_token}, kT0));
  CHECK(store->get(hex_id(1))->attempt == 2);
  REQUIRE(store->claim(kNode, 60.0)->id == hex_id(1));  // held while the node "dies"
  CHECK(store->recover(kNode, kT0) == 1);               // job 2 was running
  for (int k = 1; k <= 4; ++k) CHECK(store->get(hex_id(k))->status == "queued");
  CHECK(store->count_queued() == 4);
  const JobRow two_now = *store->get(hex_id(2));
  CHECK(two_now.attempt == 2);
  CHECK_FALSE(two_now.stage.has_value());
  CHECK_FALSE(two_now.fraction.has_value());
  CHECK_FALSE(two_now.lease_node.has_value());
  CHECK(two_now.started == kT0);  // the first start is kept
  CHECK(store->get(hex_id(1))->attempt == 2);
  CHECK(store->get(hex_id(3))->attempt == 1);
  CHECK(store->claim(kNode, 60.0)->id == hex_id(1));  // oldest first again
}

TEST_CASE("store: an expired lease is reaped, the job runs again, the old holder writes nothing") {
  TestDatabase db;
  const auto store = db.open();
  store->insert(job(1));
  const JobLease a = run(*store, hex_id(1), "node-a", 0.2);
  CHECK(store->reap(kT0) == 0);  // not expired yet
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  CHECK(store->reap(kT0) == 1);
  CHECK(store->get(hex_id(1))->status == "queued");
  CHECK(store->get(hex_id(1))->attempt == 2);
  const JobLease b = run(*store, hex_id(1), "node-b");
  CHECK(b.token > a.token);
  // Node a comes back (a stall, a partition) and finds its lease gone: every write is refused.
  CHECK_FALSE(store->renew(hex_id(1), a, 60.0).held);
  store->update_progress(hex_id(1), a, Stage::shearing, 0.9, 0.9, 1.0, kT0);
  CHECK_FALSE(store->get(hex_id(1))->stage.has_value());
  CHECK_FALSE(store->finish_succeeded(hex_id(1), a, "{}", sections(30.0), kT0));
  CHECK_FALSE(store->result(hex_id(1), "parameters").has_value());
  CHECK_FALSE(store->finish_failed(hex_id(1), a, "{}", kT0));
  CHECK_FALSE(store->finish_cancelled(hex_id(1), a, kT0));
  CHECK_FALSE(store->release(hex_id(1), a, kT0));
  CHECK(store->get(hex_id(1))->status == "running");
  // The same token from another node is not the lease either.
  CHECK_FALSE(store->renew(hex_id(1), {"node-a", b.token}, 60.0).held);
  CHECK(store->renew(hex_id(1), b, 60.0).held);
  CHECK(store->finish_succeeded(hex_id(1), b, "{}", sections(31.0), kT0));
  const JobRow done = *store->get(hex_id(1));
  CHECK(done.status == "succeeded");
  CHECK(done.lease_node == "node-b");
  CHECK(json::parse(*store->result(hex_id(1), "parameters"))["peak_phi_ds_deg"] == 31.0);
  CHECK(store->reap(kT0) == 0);  // an ended job is never reaped
}

TEST_CASE("store: a job whose node died after a cancellation was asked for ends cancelled") {
  TestDatabase db;
  const auto store = db.open();
  store->insert(job(1));
  const JobLease a = run(*store, hex_id(1), "node-a", 0.2);
  CHECK(store->request_cancel(hex_id(1), kT0) == Store::CancelRequest::requested);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  CHECK(store->reap(kT0) == 1);  // taken back: cancelled, not re-queued
  CHECK(store->get(hex_id(1))->status == "cancelled");
  CHECK(store->get(hex_id(1))->attempt == 1);
  CHECK_FALSE(store->claim(kNode, 60.0).has_value());
  CHECK_FALSE(store->finish_succeeded(hex_id(1), a, "{}", sections(30.0), kT0));
  // The same when its node gives it back at a shutdown before it saw the cancellation.
  store->insert(job(2));
  const JobLease b = run(*store, hex_id(2));
  CHECK(store->request_cancel(hex_id(2), kT0) == Store::CancelRequest::requested);
  CHECK(store->release(hex_id(2), b, kT0));
  CHECK(store->get(hex_id(2))->status == "cancelled");
  CHECK_FALSE(store->claim(kNode, 60.0).has_value());
}

TEST_CASE("store: claims on many threads take every job exactly once, oldest first") {
  TestDatabase db;
  const auto store = db.open(4);
  constexpr int kJobs = 60, kThreads = 6;
  for (int k = 0; k < kJobs; ++k) store->insert(job(k));
  std::mutex m;
  std::vector<std::string> claimed;
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      try {
        const std::string node = "node-" + std::to_string(t);
        std::int64_t last_seq = 0;
        while (const std::optional<JobRow> row = store->claim(node, 60.0)) {
          if (row->seq <= last_seq) ++errors;  // each claim takes an older-first job
          last_seq = row->seq;
          std::lock_guard lock(m);
          claimed.push_back(row->id);
        }
      } catch (const std::exception& e) {
        MESSAGE(e.what());
        ++errors;
      }
    });
  for (std::thread& th : threads) th.join();
  CHECK(errors == 0);
  std::sort(claimed.begin(), claimed.end());
  CHECK(claimed.size() == kJobs);
  CHECK(std::adjacent_find(claimed.begin(), claimed.end()) == claimed.end());  // no job twice
}

TEST_CASE("store: deletion of a job: unknown, unfinished, in a series, deleted with its results") {
  TestDatabase db;
  const auto store = db.open();
  store->insert(job(1));
  CHECK(store->remove(hex_id(9)) == Store::DeleteResult::not_found);
  CHECK(store->remove(hex_id(1)) == Store::DeleteResult::not_finished);
  const JobLease lease = run(*store, hex_id(1));
  CHECK(store->remove(hex_id(1)) == Store::DeleteResult::not_finished);
  CHECK(store->finish_succeeded(hex_id(1), lease, "{}", sections(30.0), kT0));
  CHECK(store->remove(hex_id(1)) == Store::DeleteResult::deleted);
  CHECK_FALSE(store->get(hex_id(1)).has_value());
  CHECK_FALSE(store->result(hex_id(1), "parameters").has_value());

  const SeriesRow s = series("5e00000000000001", "x");
  JobRow member = job(2);
  member.series_id = s.id;
  store->insert_series(s, {member});
  CHECK(store->request_cancel(member.id, kT0) == Store::CancelRequest::cancelled);
  CHECK(store->remove(member.id) == Store::DeleteResult::in_series);
}

TEST_CASE("store: an Idempotency-Key is unique, a second job with it is refused") {
  TestDatabase db;
  const auto store = db.open();
  JobRow a = job(1);
  a.idempotency_key = "lab-7-run-3";
  store->insert(a);
  JobRow b = job(2);
  b.idempotency_key = "lab-7-run-3";
  CHECK_THROWS_AS(store->insert(b), std::runtime_error);  // SqliteError or PgError
  CHECK_FALSE(store->get(b.id).has_value());
  CHECK(store->find_by_idempotency_key("lab-7-run-3")->id == a.id);
  CHECK_FALSE(store->find_by_idempotency_key("other").has_value());
  CHECK_THROWS_AS(store->insert(job(1)), std::runtime_error);  // the same id again
}

TEST_CASE("store: history is newest first, filtered, and pages by seq without repeats") {
  TestDatabase db;
  const auto store = db.open();
  for (int k = 0; k < 7; ++k) {
    JobRow r = job(k, day(k + 1));
    r.preset = std::string(k % 2 == 0 ? "D" : "A");
    r.label = std::string(k < 3 ? "early" : "late");
    store->insert(r);
  }
  CHECK(store->request_cancel(hex_id(4), kT0) == Store::CancelRequest::cancelled);
  HistoryQuery all;
  all.limit = 3;
  std::vector<JobRow> page = store->history(all);
  REQUIRE(page.size() == 4);  // limit + 1: there is a next page
  CHECK(page[0].id == hex_id(6));
  CHECK(page[2].id == hex_id(4));
  std::vector<std::string> seen;
  std::optional<std::int64_t> cursor;
  for (int guard = 0; guard < 10; ++guard) {
    HistoryQuery q;
    q.limit = 3;
    q.before_seq = cursor;
    page = store->history(q);
    for (std::size_t i = 0; i < std::min<std::size_t>(3, page.size()); ++i)
      seen.push_back(page[i].id);
    if (page.size() <= 3) break;
    cursor = page[2].seq;
  }
  CHECK(seen == std::vector<std::string>{hex_id(6), hex_id(5), hex_id(4), hex_id(3), hex_id(2),
                                         hex_id(1), hex_id(0)});
  HistoryQuery f;
  f.preset = "A";
  f.label = "late";
  CHECK(store->history(f).size() == 2);  // 3 and 5
  f = {};
  f.status = "cancelled";
  REQUIRE(store->history(f).size() == 1);
  CHECK(store->history(f)[0].id == hex_id(4));
  f = {};
  f.created_after = "2026-01-02T00:00:00.000Z";
  f.created_before = "2026-01-05T00:00:00.000Z";
  const std::vector<JobRow> range = store->history(f);
  REQUIRE(range.size() == 2);  // created on the 3rd and the 4th
  CHECK(range[0].id == hex_id(3));
  CHECK(range[1].id == hex_id(2));
}

TEST_CASE("store: a series and its jobs are stored all or none") {
  TestDatabase db;
  const auto store = db.open();
  SeriesRow s = series("5e00000000000001", "glass beads");
  s.preset = "D";
  s.idempotency_key = "lab-7-env";
  std::vector<JobRow> jobs = {job(1), job(2), job(1)};  // the third repeats an id
  for (JobRow& j : jobs) j.series_id = s.id;
  CHECK_THROWS_AS(store->insert_series(s, jobs), std::runtime_error);
  CHECK_FALSE(store->get_series(s.id).has_value());
  CHECK_FALSE(store->get(hex_id(1)).has_value());
  jobs[2] = job(3);
  jobs[2].series_id = s.id;
  store->insert_series(s, jobs);
  const std::optional<SeriesRow> got = store->get_series(s.id);
  REQUIRE(got);
  CHECK(got->status == "queued");
  CHECK(got->label == "glass beads");
  CHECK_FALSE(got->envelope_json.has_value());
  CHECK(store->find_series_by_idempotency_key("lab-7-env")->id == s.id);
  CHECK_FALSE(store->find_series_by_idempotency_key("lab-7-run-3").has_value());
  const std::vector<JobRow> members = store->series_jobs(s.id);
  REQUIRE(members.size() == 3);
  CHECK(members[0].id == hex_id(1));
  CHECK(members[2].id == hex_id(3));
  CHECK(store->remove_series(s.id) == Store::DeleteResult::not_finished);
  CHECK(store->remove_series("5e00000000000009") == Store::DeleteResult::not_found);
}

TEST_CASE("store: the series' status follows its jobs and the last success writes the envelope") {
  TestDatabase db;
  const auto store = db.open();
  const SeriesRow s = series("5e00000000000002", "env");
  std::vector<JobRow> jobs = {job(1), job(2), job(3)};
  for (JobRow& j : jobs) j.series_id = s.id;
  store->insert_series(s, jobs);
  const JobLease one = run(*store, hex_id(1));
  CHECK(store->get_series(s.id)->status == "running");
  CHECK(store->finish_succeeded(hex_id(1), one, "{}", sections(30.0), kT0));
  const JobLease two = run(*store, hex_id(2));
  CHECK(store->finish_succeeded(hex_id(2), two, "{}", sections(31.0), kT0));
  CHECK_FALSE(store->get_series(s.id)->envelope_json.has_value());  // one to go
  const JobLease three = run(*store, hex_id(3));
  CHECK(store->finish_succeeded(hex_id(3), three, "{}", sections(32.0), kT0));
  const SeriesRow done = *store->get_series(s.id);
  CHECK(done.status == "succeeded");
  REQUIRE(done.envelope_json.has_value());
  const json envelope = json::parse(*done.envelope_json);
  REQUIRE(envelope.contains("peak"));
  CHECK(envelope["peak"]["points"].size() == 3);
  HistoryQuery q;
  q.status = "succeeded";
  CHECK(store->series_history(q).size() == 1);
  q.status = "queued";
  CHECK(store->series_history(q).empty());
  CHECK(store->remove_series(s.id) == Store::DeleteResult::deleted);
  CHECK_FALSE(store->get_series(s.id).has_value());
  CHECK_FALSE(store->get(hex_id(1)).has_value());
  CHECK_FALSE(store->result(hex_id(3), "parameters").has_value());
}

TEST_CASE("store: a failed job fails its series, series history filters and pages") {
  TestDatabase db;
  const auto store = db.open();
  for (int k = 0; k < 3; ++k) {
    const SeriesRow s = series(hex_id(k), k == 0 ? "first" : "other", day(k + 1));
    std::vector<JobRow> jobs = {job(10 * k + 1), job(10 * k + 2), job(10 * k + 3)};
    for (JobRow& j : jobs) j.series_id = s.id;
    store->insert_series(s, jobs);
  }
  const JobLease one = run(*store, hex_id(1));
  CHECK(store->finish_failed(hex_id(1), one, "{}", kT0));
  CHECK(store->get_series(hex_id(0))->status == "failed");
  HistoryQuery q;
  q.limit = 1;
  const std::vector<SeriesRow> page = store->series_history(q);
  REQUIRE(page.size() == 2);
  CHECK(page[0].id == hex_id(2));
  q.before_seq = page[0].seq;
  CHECK(store->series_history(q)[0].id == hex_id(1));
  HistoryQuery f;
  f.label = "first";
  CHECK(store->series_history(f).size() == 1);
  f = {};
  f.status = "failed";
  CHECK(store->series_history(f).size() == 1);
  f = {};
  f.created_after = "2026-01-01T00:00:00.000Z";
  CHECK(store->series_history(f).size() == 2);
}

TEST_CASE("store: readers and writers on many threads at once") {
  TestDatabase db;
  const auto store = db.open(3);
  constexpr int kThreads = 6, kJobs = 10;
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      try {
        for (int k = 0; k < kJobs; ++k) {
          const int n = t * 100 + k;
          store->insert(job(n));
          // This thread's claim may take another thread's job: each has inserted one more
          // than it claimed, so one is free for it (a few tries for PostgreSQL's snapshots).
          std::optional<JobRow> row;
          for (int tries = 0; !row && tries < 100; ++tries) row = store->claim(kNode, 60.0);
          if (!row) {
            ++errors;
            continue;
          }
          const JobLease lease{kNode, row->lease_token};
          if (!store->mark_running(row->id, lease, kT0)) ++errors;
          store->update_progress(row->id, lease, Stage::shearing, 0.5, 0.1, 1.0, kT0);
          if (!store->finish_succeeded(row->id, lease, "{}", sections(30.0), kT0)) ++errors;
          if (store->get(row->id)->status != "succeeded") ++errors;
          HistoryQuery q;
          q.limit = 5;
          if (store->history(q).empty()) ++errors;
        }
      } catch (const std::exception& e) {
        MESSAGE(e.what());
        ++errors;
      }
    });
  for (std::thread& th : threads) th.join();
  CHECK(errors == 0);
  CHECK(store->counts_by_status().at("succeeded") == kThreads * kJobs);
}

TEST_CASE("postgresql: nodes starting together migrate once, under the advisory lock") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  constexpr int kNodes = 4;
  std::atomic<int> applied{0}, errors{0};
  std::vector<std::thread> nodes;
  for (int k = 0; k < kNodes; ++k)
    nodes.emplace_back([&] {
      try {
        PgConnection c(db.db());
        applied += migrate(c);
      } catch (const std::exception& e) {
        MESSAGE(e.what());
        ++errors;
      }
    });
  for (std::thread& n : nodes) n.join();
  CHECK(errors == 0);
  CHECK(applied == latest_schema_version());  // each migration by one node only
  CHECK(db.open()->schema_version() == latest_schema_version());
}

TEST_CASE("postgresql: a database newer than the binary is refused and left unchanged") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  db.open();
  {
    PgConnection c(db.db());
    c.run("UPDATE schema_version SET version = $1::integer", latest_schema_version() + 1);
  }
  CHECK_THROWS_AS(db.open(), SchemaTooNew);
  PgConnection c(db.db());
  CHECK(PgRow(c.query("SELECT version FROM schema_version"), 0).integer(0) ==
        latest_schema_version() + 1);
}

TEST_CASE("postgresql: a node's start takes back its own leases, not another live node's") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  const auto a = db.open();
  const auto b = db.open();  // a second node on the same database
  a->insert(job(1));
  a->insert(job(2));
  run(*a, hex_id(1), "node-a");
  run(*b, hex_id(2), "node-b");
  CHECK(a->recover("node-a", kT0) == 1);  // node-a restarted under its name
  CHECK(a->get(hex_id(1))->status == "queued");
  CHECK(a->get(hex_id(2))->status == "running");  // node-b's job is left alone
}

TEST_CASE("postgresql: a node of the one-node versions still on the database is refused") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  {
    PgConnection old_node(db.db());  // holds the node lock as those versions did
    old_node.run("SELECT pg_advisory_lock($1::bigint)", std::string("8316008181144907641"));
    CHECK_THROWS_WITH_AS(db.open(), doctest::Contains("earlier version"), std::runtime_error);
  }  // it stopped: its lock went with its connection
  const auto store = db.open();
  // Nodes of this version share the database, also when they start at the same moment (the
  // check of the old lock must not refuse one node for another's check).
  constexpr int kNodes = 6;
  std::atomic<int> errors{0};
  std::vector<std::thread> nodes;
  for (int k = 0; k < kNodes; ++k)
    nodes.emplace_back([&] {
      for (int round = 0; round < 5; ++round) try {
          db.open(1);
        } catch (const std::exception& e) {
          MESSAGE(e.what());
          ++errors;
        }
    });
  for (std::thread& n : nodes) n.join();
  CHECK(errors == 0);
}

TEST_CASE("postgresql: a node hears another node's changes (LISTEN/NOTIFY)") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  const auto listener = db.open();
  const auto other = db.open();
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::string> heard;
  listener->watch([&](const std::string& id) {
    std::lock_guard lock(m);
    heard.push_back(id);
    cv.notify_all();
  });
  const auto heard_id = [&](const std::string& id) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, std::chrono::seconds(10),
                       [&] { return std::find(heard.begin(), heard.end(), id) != heard.end(); });
  };
  // The listener is up once it announces itself with an empty id.
  REQUIRE(heard_id(""));
  other->insert(job(1));
  CHECK(heard_id(hex_id(1)));
  {
    std::lock_guard lock(m);
    heard.clear();
  }
  const JobLease lease = run(*other, hex_id(1), "node-b");
  CHECK(heard_id(hex_id(1)));  // queued -> running
  {
    std::lock_guard lock(m);
    heard.clear();
  }
  CHECK(other->request_cancel(hex_id(1), kT0) == Store::CancelRequest::requested);
  CHECK(heard_id(hex_id(1)));  // the cancellation, for the node that runs the job
  CHECK(other->finish_cancelled(hex_id(1), lease, kT0));
  listener->watch({});  // no callback after this: `heard` and its mutex go before the store
}

TEST_CASE(
    "postgresql: a broken connection or a lost lock conflict is worth a retry (503), not a bug") {
  // The classification of PgError that the exception handler answers with 503 /problems/busy.
  CHECK(PgError("", "connection broke").transient());
  CHECK(PgError("08006", "connection failure").transient());
  CHECK(PgError("40P01", "deadlock detected").transient());
  CHECK(PgError("57P01", "terminating connection due to administrator command").transient());
  CHECK_FALSE(PgError("23505", "duplicate key").transient());
  CHECK_FALSE(PgError("42601", "syntax error").transient());
}

TEST_CASE("postgresql: connections name themselves shearbox unless the URL names them") {
  TestDatabase db;
  REQUIRE(db.postgresql());
  const auto name_of = [](PgConnection& c) {
    return c.query("SELECT current_setting('application_name')").text(0, 0);
  };
  PgConnection plain(db.db());
  CHECK(name_of(plain) == "shearbox");
  PgConnection named(db.db() + "?application_name=lab-7");
  CHECK(name_of(named) == "lab-7");
}

TEST_CASE("postgresql: an unreachable server is a PgError naming the connection, not a hang") {
  // A port nothing listens on (the cluster's own, plus one, is free with high odds; the
  // connect_timeout bounds the case either way).
  CHECK_THROWS_AS(PgConnection("postgresql://shearbox@127.0.0.1:1/postgres?connect_timeout=5"),
                  PgError);
}
