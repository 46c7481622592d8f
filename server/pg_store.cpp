#include "server/pg_store.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "server/migrations.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::insert_pg_job;
using detail::pg_job_rows;
using detail::select_jobs;

namespace {

// The node lock of the shearbox versions that ran one node per database (before leases): such
// a node takes every running job as its own at start-up and writes unfenced, so nodes of this
// version must not share a database with it. Its key: "shearbox" in ASCII with the last bit set.
constexpr const char* kOneNodeLockKey = "8316008181144907641";

// Shared mode: those versions held the lock exclusively, so this fails only while one of them
// runs, never because another node of this version is checking at the same moment.
void refuse_one_node_versions(PgConnection& c) {
  if (c.run("SELECT pg_try_advisory_lock_shared($1::bigint)", std::string(kOneNodeLockKey))
          .text(0, 0) != "t")
    throw std::runtime_error(
        "a shearbox serve of an earlier version (one node per database) uses this PostgreSQL "
        "database; stop it before starting nodes of this version (docs/SERVICE.md, \"Many "
        "nodes\")");
  c.run("SELECT pg_advisory_unlock_shared($1::bigint)", std::string(kOneNodeLockKey));
}

}  // namespace

PgStore::PgStore(const std::string& url, int connections) : url_(url) {
  for (int k = 0; k < std::max(1, connections); ++k) pool_.add(std::make_unique<PgConnection>(url));
  refuse_one_node_versions(pool_.first());
  migrate(pool_.first());
}

PgStore::~PgStore() { watch({}); }

void PgStore::watch(std::function<void(const std::string& job_id)> on_change) {
  // The listener of an earlier call stops first: after watch({}) returns, no callback runs.
  stop_listening_ = true;
  if (listener_.joinable()) listener_.join();
  stop_listening_ = false;
  if (on_change) listener_ = std::thread([this, f = std::move(on_change)] { listen(f); });
}

void PgStore::listen(const std::function<void(const std::string&)>& on_change) {
  // A connection of its own, kept for LISTEN; when it breaks (a server restart) it is made
  // again and every waiter is woken once, since announcements in between are lost.
  std::unique_ptr<PgConnection> c;
  while (!stop_listening_) {
    try {
      if (!c) {
        c = std::make_unique<PgConnection>(url_);
        c->exec("LISTEN shearbox_jobs");
        on_change("");
      }
      for (const std::string& id : c->wait_for_notifications(200)) on_change(id);
    } catch (const PgError&) {
      c.reset();
      for (int k = 0; k < 10 && !stop_listening_; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

PgStore::Lease PgStore::lease() {
  Lease c = pool_.lease();
  c->ensure_ok();  // never throws; if it stays broken, the query throws PgError naming why
  return c;
}

std::vector<JobRow> detail::pg_job_rows(const PgResult& r) {
  std::vector<JobRow> rows;
  for (int i = 0; i < r.rows(); ++i) rows.push_back(read_job_row(PgRow(r, i)));
  return rows;
}

void PgStore::insert(const JobRow& r) {
  Lease c = lease();
  PgTransaction tx(*c);
  insert_pg_job(*c, r);
  tx.commit();
}

void detail::insert_pg_job(PgConnection& db, const JobRow& r) {
  db.run(
      "INSERT INTO jobs (id, status, preset, label, request_json, idempotency_key, body_hash, "
      "attempt, created, updated, series_id) VALUES ($1, $2, $3, $4, $5, $6, $7, $8::bigint, $9, "
      "$10, $11)",
      r.id, r.status, r.preset, r.label, r.request_json, r.idempotency_key, r.body_hash, r.attempt,
      r.created, r.updated, r.series_id);
  // Idle workers of every node wake at commit (PgStore::watch).
  db.run("SELECT pg_notify('shearbox_jobs', $1)", r.id);
}

Store::DeleteResult PgStore::remove(const std::string& id) {
  Lease c = lease();
  PgTransaction tx(*c);
  // FOR UPDATE: a worker cannot start the job between this check and the DELETE.
  const PgResult r = c->run("SELECT status, series_id FROM jobs WHERE id = $1 FOR UPDATE", id);
  if (r.rows() == 0) return DeleteResult::not_found;
  if (!r.is_null(0, 1)) return DeleteResult::in_series;
  const std::string status = r.text(0, 0);
  if (status == "queued" || status == "running") return DeleteResult::not_finished;
  c->run("DELETE FROM results WHERE job_id = $1", id);
  c->run("DELETE FROM jobs WHERE id = $1", id);
  tx.commit();
  return DeleteResult::deleted;
}

std::optional<JobRow> PgStore::get(const std::string& id) {
  Lease c = lease();
  std::vector<JobRow> rows = pg_job_rows(c->run(select_jobs("WHERE id = $1").c_str(), id));
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::optional<JobRow> PgStore::find_by_idempotency_key(const std::string& key) {
  Lease c = lease();
  std::vector<JobRow> rows =
      pg_job_rows(c->run(select_jobs("WHERE idempotency_key = $1").c_str(), key));
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::vector<JobRow> PgStore::history(const HistoryQuery& q) {
  // One constant statement: a NULL parameter switches its filter off.
  static const std::string sql = select_jobs(
      "WHERE ($1::text IS NULL OR status = $1) AND ($2::text IS NULL OR preset = $2) "
      "AND ($3::text IS NULL OR label = $3) AND ($4::text IS NULL OR created > $4) "
      "AND ($5::text IS NULL OR created < $5) AND ($6::bigint IS NULL OR seq < $6) "
      "ORDER BY seq DESC LIMIT $7::bigint");
  Lease c = lease();
  return pg_job_rows(c->run(sql.c_str(), q.status, q.preset, q.label, q.created_after,
                            q.created_before, q.before_seq,
                            static_cast<std::int64_t>(q.limit) + 1));
}

std::optional<std::string> PgStore::result(const std::string& id, const std::string& section) {
  Lease c = lease();
  const PgResult r =
      c->run("SELECT content FROM results WHERE job_id = $1 AND section = $2", id, section);
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::map<std::string, std::int64_t> PgStore::counts_by_status() {
  Lease c = lease();
  const PgResult r = c->query("SELECT status, count(*) FROM jobs GROUP BY status");
  std::map<std::string, std::int64_t> out;
  for (int i = 0; i < r.rows(); ++i) out[r.text(i, 0)] = PgRow(r, i).integer(1);
  return out;
}

std::int64_t PgStore::count_queued() {
  Lease c = lease();
  const PgResult r = c->query("SELECT count(*) FROM jobs WHERE status = 'queued'");
  return PgRow(r, 0).integer(0);
}

bool PgStore::ping() {
  try {
    Lease c = lease();
    return c->query("SELECT count(*) FROM jobs WHERE seq < 0").rows() == 1;
  } catch (const PgError&) {
    return false;
  }
}

std::int64_t PgStore::schema_version() {
  Lease c = lease();
  const PgResult r = c->query("SELECT version FROM schema_version");
  return PgRow(r, 0).integer(0);
}

}  // namespace shearbox::server
