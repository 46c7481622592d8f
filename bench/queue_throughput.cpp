// The job store as the queue of many nodes, under load (issue 28): is the database the
// bottleneck? `workers` threads, each a node of its own with its own connection pool, drain
// `jobs` queued jobs through the whole life of a job as a worker makes it (claim, running,
// progress rows, a lease renewal, the final transaction with every result section), while
// `readers` threads read status documents' rows and history pages as clients polling would.
// Prints job lives per second (each one claim), claim and status-read latencies, and reads per
// second. Usage:
//   queue_throughput DB [--jobs N] [--workers T] [--readers R] [--progress K] [--result-kb KB]
// DB is a postgresql:// URL (a database of its own: the bench fills it) or a SQLite file path.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "server/store.hpp"
#include "server/timestamps.hpp"

namespace {

using namespace shearbox;
using namespace shearbox::server;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string db;
  int jobs = 2000, workers = 4, readers = 2, progress = 4, result_kb = 200;
};

Options parse(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: queue_throughput DB [--jobs N] [--workers T] [--readers R] "
                 "[--progress K] [--result-kb KB]\n");
    std::exit(2);
  }
  Options o;
  o.db = argv[1];
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string flag = argv[k];
    const int v = std::atoi(argv[k + 1]);
    if (flag == "--jobs") o.jobs = v;
    if (flag == "--workers") o.workers = v;
    if (flag == "--readers") o.readers = v;
    if (flag == "--progress") o.progress = v;
    if (flag == "--result-kb") o.result_kb = v;
  }
  return o;
}

// Milliseconds of each call, for percentiles.
struct Latencies {
  std::mutex m;
  std::vector<double> ms;
  void add(const std::vector<double>& more) {
    std::lock_guard lock(m);
    ms.insert(ms.end(), more.begin(), more.end());
  }
  double percentile(double p) {
    if (ms.empty()) return 0.0;
    std::sort(ms.begin(), ms.end());
    return ms[std::min(ms.size() - 1, static_cast<std::size_t>(p * ms.size()))];
  }
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

JobRow queued_job(int k) {
  JobRow r;
  r.id.assign(16, '0');
  // 16 hex digits and the terminator, written over the string's own (which is '\0' already).
  std::snprintf(r.id.data(), 17, "%016x", static_cast<unsigned>(k + 1));
  r.status = "queued";
  r.preset = std::string("D");
  r.label = "bench";
  r.request_json = R"({"preset":"D","test":{"normal_stress_kPa":100}})";
  r.created = r.updated = now_rfc3339();
  return r;
}

// One worker thread: a node of its own, living jobs until the queue is empty.
void work(const Options& o, int t, const std::string& payload, std::atomic<int>& lives,
          Latencies& claims) {
  const auto store = open_store(o.db, {.connections = 2});
  const std::string node = "bench-" + std::to_string(t);
  const std::vector<std::pair<std::string, std::string>> sections = {
      {"parameters", R"({"peak_phi_ds_deg":30})"}, {"curves", payload}};
  std::vector<double> mine;
  for (;;) {
    const Clock::time_point t0 = Clock::now();
    const std::optional<JobRow> row = store->claim(node, 10.0);
    mine.push_back(ms_since(t0));
    if (!row) break;
    const JobLease lease{node, row->lease_token};
    const std::string now = now_rfc3339();
    store->mark_running(row->id, lease, now);
    for (int p = 0; p < o.progress; ++p)
      store->update_progress(row->id, lease,
                             p < o.progress / 2 ? Stage::consolidating : Stage::shearing, 0.5, 0.1,
                             10.0, now);
    store->renew(row->id, lease, 10.0);
    if (store->finish_succeeded(row->id, lease, "{}", sections, now_rfc3339())) ++lives;
  }
  claims.add(mine);
}

// One reader thread: a status row by id (a client polling), a history page every tenth.
void read(const Options& o, const std::atomic<bool>& done, std::atomic<long>& gets,
          std::atomic<long>& pages, Latencies& latency) {
  const auto store = open_store(o.db, {.connections = 1});
  std::mt19937 rng(std::random_device{}());
  std::uniform_int_distribution<int> pick(0, o.jobs - 1);
  std::vector<double> mine;
  for (long n = 0; !done; ++n) {
    const Clock::time_point t0 = Clock::now();
    if (n % 10 == 9) {
      HistoryQuery q;
      q.limit = 20;
      store->history(q);
      ++pages;
    } else {
      store->get(queued_job(pick(rng)).id);
      mine.push_back(ms_since(t0));
      ++gets;
    }
  }
  latency.add(mine);
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  {
    const auto store = open_store(o.db, {.connections = 1});
    if (store->count_queued() != 0 || store->get(queued_job(0).id)) {
      std::fprintf(stderr, "queue_throughput: %s is not empty; give it a database of its own\n",
                   o.db.c_str());
      return 2;
    }
    for (int k = 0; k < o.jobs; ++k) store->insert(queued_job(k));
  }
  const std::string payload(static_cast<std::size_t>(o.result_kb) * 1024, 'x');
  std::atomic<int> lives{0};
  std::atomic<long> gets{0}, pages{0};
  std::atomic<bool> done{false};
  Latencies claims, status;
  const Clock::time_point t0 = Clock::now();
  std::vector<std::thread> readers, workers;
  for (int r = 0; r < o.readers; ++r)
    readers.emplace_back([&] { read(o, done, gets, pages, status); });
  for (int t = 0; t < o.workers; ++t)
    workers.emplace_back([&, t] { work(o, t, payload, lives, claims); });
  for (std::thread& w : workers) w.join();
  const double s = ms_since(t0) / 1000.0;
  done = true;
  for (std::thread& r : readers) r.join();
  std::printf(
      "%s: %d jobs by %d workers (%d progress rows, %d KB of results each) in %.2f s: "
      "%.0f job lives/s; claim p50 %.2f ms p99 %.2f ms\n",
      open_store(o.db, {.connections = 1})->kind(), lives.load(), o.workers, o.progress,
      o.result_kb, s, lives / s, claims.percentile(0.5), claims.percentile(0.99));
  std::printf(
      "  meanwhile %d readers: %.0f status reads/s (p50 %.2f ms p99 %.2f ms), %.0f history "
      "pages/s\n",
      o.readers, gets / s, status.percentile(0.5), status.percentile(0.99), pages / s);
  return lives == o.jobs ? 0 : 1;
}
