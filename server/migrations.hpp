// The schema's numbered migrations (migrations/NNN_*.sql, embedded at build time) and the
// runner that brings a database up to date at start-up.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "server/sqlite.hpp"

namespace shearbox::server {

struct Migration {
  int version;       // NNN of the file name; versions are 1, 2, 3, ... without gaps
  const char* name;  // file name, for logs
  const char* sql;   // the statements, without BEGIN/COMMIT or user_version
};

// Every migration, in version order (generated from migrations/*.sql).
const std::vector<Migration>& migrations();
inline int latest_schema_version() { return static_cast<int>(migrations().size()); }

class SchemaTooNew : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Applies the migrations above the database's user_version, up to `target` (default: all),
// each as BEGIN IMMEDIATE; sql; PRAGMA user_version = n; COMMIT. Throws SchemaTooNew for a
// database newer than this binary. Returns the number applied.
int migrate(Connection& db, int target = -1);

}  // namespace shearbox::server
