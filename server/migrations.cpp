#include "server/migrations.hpp"

#include <spdlog/spdlog.h>

#include <string>

namespace shearbox::server {

void refuse_newer_schema(std::int64_t current) {
  const int latest = latest_schema_version();
  if (current > latest)
    throw SchemaTooNew("the database is at schema version " + std::to_string(current) +
                       ", newer than this binary's " + std::to_string(latest) +
                       "; run a newer shearbox or use another --db");
}

int migrate(Connection& db, int target) {
  const int latest = latest_schema_version();
  if (target < 0 || target > latest) target = latest;
  const std::int64_t current = db.user_version();
  refuse_newer_schema(current);
  int applied = 0;
  for (const Migration& m : migrations(Dialect::sqlite)) {
    if (m.version <= current || m.version > target) continue;
    Transaction tx(db);
    db.exec(m.sql);
    // PRAGMA takes no bound parameters; the version is an integer of our own table.
    db.exec(("PRAGMA user_version = " + std::to_string(m.version)).c_str());
    tx.commit();
    spdlog::info("migration applied version={} file={}", m.version, m.name);
    ++applied;
  }
  return applied;
}

}  // namespace shearbox::server
