// The queue on SQLite (store.hpp, "the queue"): claims, leases and fenced writes. One node per
// file, so the single writer orders every claim; the lease columns still decide, as on
// PostgreSQL, which worker may write a job's end, so that a worker that outlived its lease
// (stalled past it, reaped) changes nothing.
#include <string>
#include <utility>

#include "server/sqlite_store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using detail::read_job_row;
using detail::select_jobs;
using detail::TakenBack;

namespace {

// The database's clock in seconds since 1970 (julianday has millisecond resolution).
#define SHEARBOX_SQLITE_NOW "((julianday('now') - 2440587.5) * 86400.0)"

// The clause every fenced write ends with: ?1 the job, ?2 the lease's node, ?3 its token.
#define SHEARBOX_FENCE " WHERE id = ?1 AND lease_node = ?2 AND lease_token = ?3"

// A fenced UPDATE with the job and lease bound as ?1-?3; `more` binds the rest.
template <class More>
bool fenced(Connection& db, const char* sql, const std::string& id, const JobLease& lease,
            More&& more) {
  Statement s = db.prepare(sql);
  s.bind(1, id).bind(2, lease.node).bind(3, lease.token);
  more(s);
  s.run();
  return db.changes() == 1;
}

// fenced() in a transaction of its own (the caller holds the writer's mutex).
template <class More>
bool fenced_alone(Connection& db, const char* sql, const std::string& id, const JobLease& lease,
                  More&& more) {
  Transaction tx(db);
  const bool changed = fenced(db, sql, id, lease, std::forward<More>(more));
  tx.commit();
  return changed;
}

// The reaper's statements (reap and recover): `who` selects the leases to take back. Returns
// how many jobs changed, and how many of them were running jobs put back in the queue.
TakenBack take_back_leases(Connection& db, const char* who, const std::string& now) {
  TakenBack n;
  {
    Statement s = db.prepare(
        std::string("UPDATE jobs SET " SHEARBOX_TAKE_BACK("?1") " WHERE status = 'running' AND ") +
        who + " RETURNING status");
    s.bind(1, now);
    while (s.step()) {
      ++n.changed;
      if (s.text(0) == "queued") ++n.requeued;
    }
  }
  db.prepare(std::string("UPDATE jobs SET lease_node = NULL, lease_expires = NULL "
                         "WHERE status = 'queued' AND lease_node IS NOT NULL AND ") +
             who)
      .run();
  n.changed += static_cast<int>(db.changes());
  return n;
}

}  // namespace

std::optional<JobRow> SqliteStore::claim(const std::string& node, double lease_s) {
  static const std::string sql =
      "UPDATE jobs SET lease_node = ?1, lease_token = lease_token + 1, cancel_requested = 0, "
      "lease_expires = " SHEARBOX_SQLITE_NOW
      " + ?2 WHERE seq = (SELECT seq FROM jobs WHERE status = 'queued' AND "
      "(lease_node IS NULL OR lease_expires < " SHEARBOX_SQLITE_NOW
      ") ORDER BY seq LIMIT 1) RETURNING " +
      std::string(detail::kJobColumns);
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  std::optional<JobRow> row;
  {
    Statement s = writer_->prepare(sql);
    s.bind(1, node).bind(2, lease_s);
    if (s.step()) row = read_job_row(s);
  }
  tx.commit();
  return row;
}

LeaseState SqliteStore::renew(const std::string& id, const JobLease& lease, double lease_s) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  LeaseState state;
  {
    Statement s = writer_->prepare("UPDATE jobs SET lease_expires = " SHEARBOX_SQLITE_NOW
                                   " + ?4" SHEARBOX_FENCE
                                   " AND status IN ('queued', 'running') RETURNING "
                                   "cancel_requested");
    s.bind(1, id).bind(2, lease.node).bind(3, lease.token).bind(4, lease_s);
    if (s.step()) state = {true, s.integer(0) != 0};
  }
  tx.commit();
  return state;
}

bool SqliteStore::mark_running(const std::string& id, const JobLease& lease,
                               const std::string& now) {
  std::lock_guard lock(write_mutex_);
  return fenced_alone(*writer_,
                      "UPDATE jobs SET status = 'running', started = coalesce(started, ?4), "
                      "updated = ?4, stage = NULL, fraction = NULL, displacement_mm = NULL, "
                      "eta_s = NULL" SHEARBOX_FENCE " AND status = 'queued'",
                      id, lease, [&](Statement& s) { s.bind(4, now); });
}

void SqliteStore::update_progress(const std::string& id, const JobLease& lease, Stage stage,
                                  double fraction, double displacement_mm,
                                  std::optional<double> eta_s, const std::string& now) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  fenced(*writer_,
         "UPDATE jobs SET stage = ?4, fraction = ?5, displacement_mm = ?6, eta_s = ?7, "
         "updated = ?8" SHEARBOX_FENCE " AND status = 'running'",
         id, lease, [&](Statement& s) {
           s.bind(4, stage_name(stage)).bind(5, fraction).bind(6, displacement_mm);
           s.bind(7, eta_s).bind(8, now);
         });
  tx.commit();
}

bool SqliteStore::finish_succeeded(const std::string& id, const JobLease& lease,
                                   const std::string& summary_json,
                                   const std::vector<std::pair<std::string, std::string>>& sections,
                                   const std::string& now) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  // The fenced status change first: a lost lease rolls back before any result is written.
  if (!fenced(*writer_,
              "UPDATE jobs SET status = 'succeeded', finished = ?4, updated = ?4, "
              "summary_json = ?5, stage = ?6, fraction = 1.0, eta_s = 0.0, error_json = NULL, "
              "lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
              id, lease, [&](Statement& s) {
                s.bind(4, now).bind(5, summary_json).bind(6, stage_name(Stage::analysing));
              }))
    return false;
  writer_->prepare("DELETE FROM results WHERE job_id = ?1").bind(1, id).run();
  for (const auto& [section, content] : sections)
    writer_->prepare("INSERT INTO results (job_id, section, content) VALUES (?1, ?2, ?3)")
        .bind(1, id)
        .bind(2, section)
        .bind(3, content)
        .run();
  store_envelope_if_complete(id);
  tx.commit();
  return true;
}

bool SqliteStore::finish_failed(const std::string& id, const JobLease& lease,
                                const std::string& error_json, const std::string& now) {
  std::lock_guard lock(write_mutex_);
  return fenced_alone(
      *writer_,
      "UPDATE jobs SET status = 'failed', finished = ?4, updated = ?4, error_json = ?5, "
      "eta_s = NULL, lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
      id, lease, [&](Statement& s) { s.bind(4, now).bind(5, error_json); });
}

bool SqliteStore::finish_cancelled(const std::string& id, const JobLease& lease,
                                   const std::string& now) {
  std::lock_guard lock(write_mutex_);
  return fenced_alone(*writer_,
                      "UPDATE jobs SET status = 'cancelled', finished = ?4, updated = ?4, "
                      "eta_s = NULL, lease_expires = NULL" SHEARBOX_FENCE " AND status = 'running'",
                      id, lease, [&](Statement& s) { s.bind(4, now); });
}

bool SqliteStore::release(const std::string& id, const JobLease& lease, const std::string& now) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  // A running job as the reaper takes it back; a claimed job that had not started is only freed.
  bool changed =
      fenced(*writer_,
             "UPDATE jobs SET " SHEARBOX_TAKE_BACK("?4") SHEARBOX_FENCE " AND status = 'running'",
             id, lease, [&](Statement& s) { s.bind(4, now); });
  if (!changed)
    changed = fenced(
        *writer_,
        "UPDATE jobs SET lease_node = NULL, lease_expires = NULL, updated = ?4" SHEARBOX_FENCE
        " AND status = 'queued'",
        id, lease, [&](Statement& s) { s.bind(4, now); });
  tx.commit();
  return changed;
}

Store::CancelRequest SqliteStore::request_cancel(const std::string& id, const std::string& now) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  std::optional<std::string> status;
  {
    Statement s = writer_->prepare("SELECT status FROM jobs WHERE id = ?1");
    s.bind(1, id);
    if (s.step()) status = s.text(0);
  }
  CancelRequest out = CancelRequest::not_found;
  if (!status) {
  } else if (*status == "queued") {
    writer_
        ->prepare(
            "UPDATE jobs SET status = 'cancelled', finished = ?2, updated = ?2, "
            "eta_s = NULL, lease_expires = NULL WHERE id = ?1")
        .bind(1, id)
        .bind(2, now)
        .run();
    out = CancelRequest::cancelled;
  } else if (*status == "running") {
    writer_->prepare("UPDATE jobs SET cancel_requested = 1, updated = ?2 WHERE id = ?1")
        .bind(1, id)
        .bind(2, now)
        .run();
    out = CancelRequest::requested;
  } else {
    out = CancelRequest::finished;
  }
  tx.commit();
  return out;
}

int SqliteStore::reap(const std::string& now) {
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  // A running job without a node is from before leases (migrations/005).
  const TakenBack n = take_back_leases(
      *writer_, "(lease_node IS NULL OR lease_expires < " SHEARBOX_SQLITE_NOW ")", now);
  tx.commit();
  return n.changed;
}

int SqliteStore::recover(const std::string& node, const std::string& now) {
  (void)node;  // one node per file: every lease left in it is from an earlier life of this node
  std::lock_guard lock(write_mutex_);
  Transaction tx(*writer_);
  const TakenBack n = take_back_leases(*writer_, "1", now);
  tx.commit();
  return n.requeued;
}

}  // namespace shearbox::server
