// The queue on PostgreSQL (store.hpp, "the queue"): many nodes claim from one jobs table. A
// claim is one UPDATE whose subquery takes the oldest free queued row FOR UPDATE SKIP LOCKED,
// so concurrent claims pass each other's locked rows instead of waiting or taking the same job.
// Every later write of the worker is fenced by its node and token: once a reaper has re-queued
// the job and another node claimed it (token + 1), the old worker's writes change nothing.
// Each change that another node may wait for is announced with pg_notify on the channel
// shearbox_jobs (delivered at commit), which PgStore::watch listens to.
#include <string>

#include "server/pg_store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::pg_job_rows;
using detail::TakenBack;

namespace {

// The database's clock in seconds since 1970: every node's lease is timed by the one server.
#define SHEARBOX_PG_NOW "extract(epoch FROM clock_timestamp())::float8"

// The clause every fenced write ends with: $1 the job, $2 the lease's node, $3 its token.
#define SHEARBOX_FENCE " WHERE id = $1 AND lease_node = $2 AND lease_token = $3::bigint"

void notify(PgConnection& c, const std::string& id) {
  c.run("SELECT pg_notify('shearbox_jobs', $1)", id);
}

// A fenced UPDATE with the job and lease as $1-$3 and `more` after them; announced when it
// changed the row.
template <class... A>
bool fenced(PgConnection& c, const char* sql, const std::string& id, const JobLease& lease,
            const A&... more) {
  const bool changed = c.run(sql, id, lease.node, lease.token, more...).affected() == 1;
  if (changed) notify(c, id);
  return changed;
}

// fenced() in a transaction of its own, so that its announcement commits with the change.
template <class... A>
bool fenced_alone(PgConnection& c, const char* sql, const std::string& id, const JobLease& lease,
                  const A&... more) {
  PgTransaction tx(c);
  const bool changed = fenced(c, sql, id, lease, more...);
  tx.commit();
  return changed;
}

// The reaper's statements (reap and recover), in the caller's transaction; `who` selects the
// leases to take back, with $2 free for it. Returns how many jobs changed, and how many of them
// were running jobs put back in the queue.
TakenBack take_back_leases(PgConnection& c, const std::string& who, const std::string& now,
                           const std::optional<std::string>& node) {
  const std::string running =
      "UPDATE jobs SET " SHEARBOX_TAKE_BACK("$1") " WHERE status = 'running' AND " + who +
      " RETURNING id, status";
  const std::string freed =
      "UPDATE jobs SET lease_node = NULL, lease_expires = NULL, updated = $1 WHERE status = "
      "'queued' AND lease_node IS NOT NULL AND " +
      who + " RETURNING id, status";
  TakenBack n;
  for (const std::string* sql : {&running, &freed}) {
    const PgResult r = c.run(sql->c_str(), now, node);
    for (int i = 0; i < r.rows(); ++i) {
      notify(c, r.text(i, 0));
      ++n.changed;
      if (sql == &running && r.text(i, 1) == "queued") ++n.requeued;
    }
  }
  return n;
}

}  // namespace

std::optional<JobRow> PgStore::claim(const std::string& node, double lease_s) {
  static const std::string sql =
      "UPDATE jobs SET lease_node = $1, lease_token = lease_token + 1, cancel_requested = 0, "
      "lease_expires = " SHEARBOX_PG_NOW
      " + $2::float8 WHERE seq = (SELECT seq FROM jobs WHERE status = 'queued' AND "
      "(lease_node IS NULL OR lease_expires < " SHEARBOX_PG_NOW
      ") ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING " +
      std::string(detail::kJobColumns);
  Lease c = lease();
  std::vector<JobRow> rows = pg_job_rows(c->run(sql.c_str(), node, lease_s));
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

LeaseState PgStore::renew(const std::string& id, const JobLease& lease_, double lease_s) {
  Lease c = lease();
  const PgResult r =
      c->run("UPDATE jobs SET lease_expires = " SHEARBOX_PG_NOW " + $4::float8" SHEARBOX_FENCE
             " AND status IN ('queued', 'running') RETURNING cancel_requested",
             id, lease_.node, lease_.token, lease_s);
  if (r.rows() == 0) return {};
  return {true, PgRow(r, 0).integer(0) != 0};
}

bool PgStore::mark_running(const std::string& id, const JobLease& lease_, const std::string& now) {
  Lease c = lease();
  return fenced_alone(*c,
                      "UPDATE jobs SET status = 'running', started = coalesce(started, $4), "
                      "updated = $4, stage = NULL, fraction = NULL, displacement_mm = NULL, "
                      "eta_s = NULL" SHEARBOX_FENCE " AND status = 'queued'",
                      id, lease_, now);
}

void PgStore::update_progress(const std::string& id, const JobLease& lease_, Stage stage,
                              double fraction, double displacement_mm, std::optional<double> eta_s,
                              const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // Announced only when the stage changes: long-polls wait for status and stage, not fractions.
  const PgResult r = c->run(
      "UPDATE jobs j SET stage = $4, fraction = $5::float8, displacement_mm = $6::float8, "
      "eta_s = $7::float8, updated = $8 FROM (SELECT stage FROM jobs WHERE id = $1 FOR UPDATE) "
      "o WHERE j.id = $1 AND j.lease_node = $2 AND j.lease_token = $3::bigint "
      "AND j.status = 'running' RETURNING o.stage IS DISTINCT FROM $4",
      id, lease_.node, lease_.token, std::string(stage_name(stage)), fraction, displacement_mm,
      eta_s, now);
  if (r.rows() == 1 && r.text(0, 0) == "t") notify(*c, id);
  tx.commit();
}

bool PgStore::finish_succeeded(const std::string& id, const JobLease& lease_,
                               const std::string& summary_json,
                               const std::vector<std::pair<std::string, std::string>>& sections,
                               const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // The series' row first: the last two jobs of a series finishing on two connections take
  // turns here, so the second sees the first's success and writes the envelope.
  const PgResult series = c->run(
      "SELECT s.id FROM series s JOIN jobs j ON j.series_id = s.id WHERE j.id = $1 "
      "FOR UPDATE OF s",
      id);
  // The fenced status change before any result: a lost lease rolls back having written nothing.
  if (!fenced(*c,
              "UPDATE jobs SET status = 'succeeded', finished = $4, updated = $4, "
              "summary_json = $5, stage = $6, fraction = 1.0, eta_s = 0.0, error_json = NULL, "
              "lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
              id, lease_, now, summary_json, std::string(stage_name(Stage::analysing))))
    return false;
  c->run("DELETE FROM results WHERE job_id = $1", id);
  for (const auto& [section, content] : sections)
    c->run("INSERT INTO results (job_id, section, content) VALUES ($1, $2, $3)", id, section,
           content);
  if (series.rows() == 1) store_envelope_if_complete(*c, series.text(0, 0));
  tx.commit();
  return true;
}

bool PgStore::finish_failed(const std::string& id, const JobLease& lease_,
                            const std::string& error_json, const std::string& now) {
  Lease c = lease();
  return fenced_alone(
      *c,
      "UPDATE jobs SET status = 'failed', finished = $4, updated = $4, error_json = $5, "
      "eta_s = NULL, lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
      id, lease_, now, error_json);
}

bool PgStore::finish_cancelled(const std::string& id, const JobLease& lease_,
                               const std::string& now) {
  Lease c = lease();
  return fenced_alone(*c,
                      "UPDATE jobs SET status = 'cancelled', finished = $4, updated = $4, "
                      "eta_s = NULL, lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
                      id, lease_, now);
}

bool PgStore::release(const std::string& id, const JobLease& lease_, const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // A running job as the reaper takes it back; a claimed job that had not started is only freed.
  const bool changed =
      fenced(*c,
             "UPDATE jobs SET " SHEARBOX_TAKE_BACK("$4") SHEARBOX_FENCE " AND status = 'running'",
             id, lease_, now) ||
      fenced(*c,
             "UPDATE jobs SET lease_node = NULL, lease_expires = NULL, updated = $4" SHEARBOX_FENCE
             " AND status = 'queued'",
             id, lease_, now);
  tx.commit();
  return changed;
}

Store::CancelRequest PgStore::request_cancel(const std::string& id, const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // FOR UPDATE: a claim or a finish on another node waits for this decision, or it for theirs.
  const PgResult r = c->run("SELECT status FROM jobs WHERE id = $1 FOR UPDATE", id);
  if (r.rows() == 0) return CancelRequest::not_found;
  const std::string status = r.text(0, 0);
  CancelRequest out = CancelRequest::finished;
  if (status == "queued") {
    c->run(
        "UPDATE jobs SET status = 'cancelled', finished = $2, updated = $2, eta_s = NULL, "
        "lease_expires = NULL WHERE id = $1",
        id, now);
    out = CancelRequest::cancelled;
  } else if (status == "running") {
    c->run("UPDATE jobs SET cancel_requested = 1, updated = $2 WHERE id = $1", id, now);
    out = CancelRequest::requested;
  }
  if (out != CancelRequest::finished) notify(*c, id);
  tx.commit();
  return out;
}

int PgStore::reap(const std::string& now) {
  Lease c = lease();
  PgTransaction tx(*c);
  // A running job without a node is from before leases (migrations/005), left by a node that
  // is gone: a node of today never runs a job without its lease.
  const TakenBack n = take_back_leases(
      *c, "(lease_node IS NULL OR lease_expires < " SHEARBOX_PG_NOW ") AND $2::text IS NULL", now,
      std::nullopt);
  tx.commit();
  return n.changed;
}

int PgStore::recover(const std::string& node, const std::string& now) {
  TakenBack n;
  {
    Lease c = lease();
    PgTransaction tx(*c);
    // This node's own leases from an earlier life (the same --node name), without waiting for
    // them to expire.
    n = take_back_leases(*c, "lease_node = $2", now, node);
    tx.commit();
  }
  reap(now);
  return n.requeued;
}

}  // namespace shearbox::server
