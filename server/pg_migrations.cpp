// The PostgreSQL migration runner (migrations.hpp): the same numbered migrations as SQLite's,
// in PostgreSQL's dialect where it differs, applied under an advisory lock.
#include <spdlog/spdlog.h>

#include <string>

#include "server/migrations.hpp"
#include "server/postgres.hpp"

namespace shearbox::server {

namespace {

// The advisory lock's key: one constant of this application ("shearbox" in ASCII, truncated to
// 63 bits), so other applications' locks on the same database do not collide with it.
constexpr const char* kLockKey = "8316008181144907640";

// Holds the session-level advisory lock for its lifetime. A node that dies holding it loses it
// with its connection, so a crash mid-migration never blocks the next start.
class MigrationLock {
 public:
  explicit MigrationLock(PgConnection& db) : db_(db) {
    db_.run("SELECT pg_advisory_lock($1::bigint)", std::string(kLockKey));
  }
  ~MigrationLock() {
    try {
      db_.run("SELECT pg_advisory_unlock($1::bigint)", std::string(kLockKey));
    } catch (const PgError&) {
      // A broken connection has released the lock already.
    }
  }
  MigrationLock(const MigrationLock&) = delete;
  MigrationLock& operator=(const MigrationLock&) = delete;

 private:
  PgConnection& db_;
};

// The schema version, creating its one-row table (version 0) on an empty database.
std::int64_t schema_version_of(PgConnection& db) {
  db.exec(
      "CREATE TABLE IF NOT EXISTS schema_version (version integer NOT NULL);"
      "INSERT INTO schema_version (version) SELECT 0 "
      "WHERE NOT EXISTS (SELECT 1 FROM schema_version)");
  const PgResult r = db.query("SELECT version FROM schema_version");
  return PgRow(r, 0).integer(0);
}

}  // namespace

int migrate(PgConnection& db, int target) {
  const int latest = latest_schema_version();
  if (target < 0 || target > latest) target = latest;
  const MigrationLock lock(db);
  const std::int64_t current = schema_version_of(db);
  refuse_newer_schema(current);
  int applied = 0;
  for (const Migration& m : migrations(Dialect::postgresql)) {
    if (m.version <= current || m.version > target) continue;
    PgTransaction tx(db);  // PostgreSQL's DDL is transactional: a failed file leaves no trace
    db.exec(m.sql);
    db.run("UPDATE schema_version SET version = $1::integer", m.version);
    tx.commit();
    spdlog::info("migration applied version={} file={}", m.version, m.name);
    ++applied;
  }
  return applied;
}

}  // namespace shearbox::server
