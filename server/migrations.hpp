// The schema's numbered migrations (migrations/NNN_*.sql, and migrations/postgresql/ where the
// dialects differ; embedded at build time) and the runners that bring a database up to date at
// start-up, one per dialect.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "server/sqlite.hpp"

namespace shearbox::server {

class PgConnection;

enum class Dialect { sqlite, postgresql };

struct Migration {
  int version;       // NNN of the file name; versions are 1, 2, 3, ... without gaps
  const char* name;  // file name, for logs ("postgresql/001_jobs.sql" for a dialect's own)
  const char* sql;   // the statements, without BEGIN/COMMIT or the version update
};

// Every migration of a dialect, in version order (generated from migrations/); both dialects
// have the same versions.
const std::vector<Migration>& migrations(Dialect dialect = Dialect::sqlite);
inline int latest_schema_version() { return static_cast<int>(migrations().size()); }

class SchemaTooNew : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws SchemaTooNew for a database at version `current`, newer than this binary.
void refuse_newer_schema(std::int64_t current);

// SQLite: applies the migrations above the database's user_version, up to `target` (default:
// all), each as BEGIN IMMEDIATE; sql; PRAGMA user_version = n; COMMIT. Throws SchemaTooNew for a
// database newer than this binary. Returns the number applied.
int migrate(Connection& db, int target = -1);

// PostgreSQL (pg_migrations.cpp): the same, under a session advisory lock so that nodes starting
// together migrate once (the others wait, then find nothing to do); the version is the one row
// of the schema_version table, updated in each migration's transaction.
int migrate(PgConnection& db, int target = -1);

}  // namespace shearbox::server
