#include "serve_command.hpp"

#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "api/specimen_store.hpp"
#include "server/migrations.hpp"
#include "server/postgres.hpp"
#include "server/service.hpp"

namespace shearbox {

namespace {

constexpr const char* kServeUsage =
    "usage: shearbox serve [options]\n"
    "\n"
    "Runs the HTTP service (GET /v1/openapi.json describes it; docs/SERVICE.md explains it) with\n"
    "an embedded SQLite database (or PostgreSQL) until SIGTERM or SIGINT.\n"
    "Every option has an environment equivalent; the flag wins.\n"
    "\n"
    "  --host ADDR            SHEARBOX_HOST            listen address (default 127.0.0.1;\n"
    "                                                  0.0.0.0 for every interface)\n"
    "  --port N               SHEARBOX_PORT            TCP port (default 8080; 0: any free)\n"
    "  --db FILE|URL          SHEARBOX_DB              SQLite database file (default\n"
    "                                                  shearbox.db; created and migrated; local\n"
    "                                                  disk only) or a postgresql:// URL\n"
    "                                                  (migrated)\n"
    "  --workers N            SHEARBOX_WORKERS         most jobs run at once (default: cores)\n"
    "  --cores N              SHEARBOX_CORES           cores the running jobs share (default:\n"
    "                                                  all); a job takes one per engine thread,\n"
    "                                                  so small jobs run side by side and a\n"
    "                                                  large one (numerics.threads 0 = auto)\n"
    "                                                  alone\n"
    "  --threads-per-job N    SHEARBOX_THREADS_PER_JOB engine threads of each job (default 0:\n"
    "                                                  the spec's numerics.threads)\n"
    "  --specimen-cache DIR   SHEARBOX_SPECIMEN_CACHE  consolidated specimens, reused by jobs\n"
    "                                                  that differ only in shearing (default\n"
    "                                                  DB.specimens; off: no cache)\n"
    "  --specimen-cache-size N SHEARBOX_SPECIMEN_CACHE_SIZE  specimens kept (default 32)\n"
    "  --queue-limit N        SHEARBOX_QUEUE_LIMIT     most jobs waiting; more get 429 (default "
    "64)\n"
    "  --token TOKEN          SHEARBOX_TOKEN           require 'Authorization: Bearer TOKEN'\n"
    "  --http-threads N       SHEARBOX_HTTP_THREADS    HTTP connection threads (default 16)\n"
    "  --max-body-bytes N     SHEARBOX_MAX_BODY_BYTES  largest request body (default 65536)\n"
    "  --on-shutdown POLICY   SHEARBOX_ON_SHUTDOWN     requeue (default): running jobs are\n"
    "                                                  cancelled and queued again for the next\n"
    "                                                  start; finish: let them finish first\n"
    "  --node NAME            SHEARBOX_NODE            this node's name among the nodes on one\n"
    "                                                  database (default HOST-PID; letters,\n"
    "                                                  digits, '.', '_', '-'); a restart with\n"
    "                                                  the same name takes its jobs back at once\n"
    "  --lease-s S            SHEARBOX_LEASE_S         seconds a job's lease lasts unrenewed\n"
    "                                                  (default 10): a dead node's jobs run\n"
    "                                                  again elsewhere this long after it died\n"
    "  --log-level LEVEL      SHEARBOX_LOG_LEVEL       trace, debug, info (default), warn, error\n"
    "  --help                                          this text\n";

struct Option {
  const char* flag;
  const char* env;
};
constexpr Option kOptions[] = {{"--host", "SHEARBOX_HOST"},
                               {"--port", "SHEARBOX_PORT"},
                               {"--db", "SHEARBOX_DB"},
                               {"--workers", "SHEARBOX_WORKERS"},
                               {"--cores", "SHEARBOX_CORES"},
                               {"--specimen-cache", "SHEARBOX_SPECIMEN_CACHE"},
                               {"--specimen-cache-size", "SHEARBOX_SPECIMEN_CACHE_SIZE"},
                               {"--threads-per-job", "SHEARBOX_THREADS_PER_JOB"},
                               {"--queue-limit", "SHEARBOX_QUEUE_LIMIT"},
                               {"--token", "SHEARBOX_TOKEN"},
                               {"--http-threads", "SHEARBOX_HTTP_THREADS"},
                               {"--max-body-bytes", "SHEARBOX_MAX_BODY_BYTES"},
                               {"--on-shutdown", "SHEARBOX_ON_SHUTDOWN"},
                               {"--node", "SHEARBOX_NODE"},
                               {"--lease-s", "SHEARBOX_LEASE_S"},
                               {"--log-level", "SHEARBOX_LOG_LEVEL"}};

long to_int(const std::string& flag, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < lo || n > hi)
    throw std::invalid_argument(flag + " must be an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got '" + v + "'");
  return n;
}

double to_seconds(const std::string& flag, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= lo && x <= hi))
    throw std::invalid_argument(flag + " must be a number of seconds in [" + std::to_string(lo) +
                                ", " + std::to_string(hi) + "], got '" + v + "'");
  return x;
}

// A node name goes into SQL rows, log lines and a Prometheus label: a short plain word.
std::string to_node_name(const std::string& flag, const std::string& v) {
  const bool plain = !v.empty() && v.size() <= 64 && std::all_of(v.begin(), v.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '.' || ch == '_' || ch == '-';
  });
  if (!plain)
    throw std::invalid_argument(flag + " must be 1 to 64 letters, digits, '.', '_' or '-', got '" +
                                v + "'");
  return v;
}

// HOST-PID: unique among the processes of one machine, and across machines by the host name.
std::string default_node_name() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') std::strcpy(host, "node");
  std::string name;
  for (const char* p = host; *p != '\0' && name.size() < 48; ++p)
    name += std::isalnum(static_cast<unsigned char>(*p)) != 0 || *p == '.' || *p == '-' ? *p : '_';
  return name + "-" + std::to_string(getpid());
}

}  // namespace

int serve_command(int argc, char** argv) {
  std::map<std::string, std::string> values;
  for (const Option& o : kOptions)
    if (const char* e = std::getenv(o.env); e != nullptr) values[o.flag] = e;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(kServeUsage, stdout);
      return 0;
    }
    std::string flag = a, value;
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      flag = a.substr(0, eq);
      value = a.substr(eq + 1);
    }
    bool known = false;
    for (const Option& o : kOptions) known = known || flag == o.flag;
    if (!known) {
      std::fprintf(stderr, "shearbox serve: unknown option '%s'\n\n%s", a.c_str(), kServeUsage);
      return 2;
    }
    if (eq == std::string::npos) {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "shearbox serve: %s needs a value\n", flag.c_str());
        return 2;
      }
      value = argv[++k];
    }
    values[flag] = value;
  }

  server::ServiceConfig cfg;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  cfg.jobs.workers = static_cast<int>(cores);
  cfg.jobs.node = default_node_name();
  std::string cache_dir;
  std::size_t cache_size = 32;
  try {
    for (const auto& [flag, v] : values) {
      if (flag == "--host") cfg.host = v;
      if (flag == "--port") cfg.port = static_cast<int>(to_int(flag, v, 0, 65535));
      if (flag == "--db") cfg.db = v;
      if (flag == "--workers") cfg.jobs.workers = static_cast<int>(to_int(flag, v, 1, 256));
      if (flag == "--cores") cfg.jobs.cores = static_cast<int>(to_int(flag, v, 1, 1024));
      if (flag == "--specimen-cache") cache_dir = v;
      if (flag == "--specimen-cache-size")
        cache_size = static_cast<std::size_t>(to_int(flag, v, 1, 100000));
      if (flag == "--threads-per-job")
        cfg.jobs.threads_per_job = static_cast<int>(to_int(flag, v, 0, 256));
      if (flag == "--queue-limit")
        cfg.jobs.queue_limit = static_cast<std::size_t>(to_int(flag, v, 0, 100000));
      if (flag == "--token") cfg.token = v;
      if (flag == "--http-threads") cfg.http_threads = static_cast<int>(to_int(flag, v, 2, 1024));
      if (flag == "--max-body-bytes")
        cfg.max_body_bytes = static_cast<std::size_t>(to_int(flag, v, 1024, 16 << 20));
      if (flag == "--node") cfg.jobs.node = to_node_name(flag, v);
      if (flag == "--lease-s") cfg.jobs.lease_s = to_seconds(flag, v, 0.5, 3600.0);
      if (flag == "--on-shutdown") {
        if (v == "requeue")
          cfg.jobs.shutdown = server::ShutdownPolicy::requeue;
        else if (v == "finish")
          cfg.jobs.shutdown = server::ShutdownPolicy::finish;
        else
          throw std::invalid_argument("--on-shutdown must be requeue or finish, got '" + v + "'");
      }
      if (flag == "--log-level") {
        const auto level = spdlog::level::from_str(v);
        if (level == spdlog::level::off && v != "off")
          throw std::invalid_argument("--log-level: unknown level '" + v + "'");
        spdlog::set_level(level);
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "shearbox serve: %s\n", e.what());
    return 2;
  }

  // Block SIGTERM/SIGINT in every thread (the ones created below inherit the mask); this thread
  // takes them with sigwait. PID 1 in a container has no default SIGTERM action, so this is what
  // makes `docker stop` a graceful stop.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<DirectorySpecimenCache> cache;
  // Beside a SQLite file; a PostgreSQL node keeps its own in the current folder.
  if (cache_dir.empty())
    cache_dir = server::is_postgresql_url(cfg.db) ? "shearbox.specimens" : cfg.db + ".specimens";
  if (cache_dir != "off") {
    try {
      cache = std::make_unique<DirectorySpecimenCache>(cache_dir, cache_size);
      cfg.jobs.specimen_cache = cache.get();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "shearbox serve: --specimen-cache %s: %s\n", cache_dir.c_str(),
                   e.what());
      return 2;
    }
  }

  try {
    server::Service service(cfg);
    service.start_in_background();
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("signal={} stopping on_shutdown={}", sig == SIGTERM ? "SIGTERM" : "SIGINT",
                 cfg.jobs.shutdown == server::ShutdownPolicy::requeue ? "requeue" : "finish");
    service.stop();
  } catch (const server::SchemaTooNew& e) {
    spdlog::critical("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::critical("cannot serve: {}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace shearbox
