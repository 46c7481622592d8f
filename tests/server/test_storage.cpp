// SQLite storage: migrations from every earlier schema version, refusal of a newer database, STRICT
// tables (the storage suite on both back ends is test_store.cpp), and the small text formats
// (timestamps, ids, cursors, the content hash).
#include <sqlite3.h>

#include "server/content_hash.hpp"
#include "server/history_cursor.hpp"
#include "server/job_id.hpp"
#include "server/migrations.hpp"
#include "server/sqlite.hpp"
#include "server/sqlite_store.hpp"
#include "server/timestamps.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::server;
using namespace shearbox::test;

namespace {

bool has_object(Connection& db, const std::string& type, const std::string& name) {
  Statement s = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = ?1 AND name = ?2");
  s.bind(1, type).bind(2, name);
  s.step();
  return s.integer(0) == 1;
}

void insert_job(Connection& db, const std::string& id) {
  db.prepare(
        "INSERT INTO jobs (id, status, label, request_json, created, updated) "
        "VALUES (?1, 'succeeded', 'old', '{}', '2026-01-01T00:00:00.000Z', "
        "'2026-01-01T00:00:00.000Z')")
      .bind(1, id)
      .run();
}

}  // namespace

TEST_CASE("the embedded migrations are numbered 1..n without gaps") {
  REQUIRE(latest_schema_version() >= 3);
  for (int k = 0; k < latest_schema_version(); ++k) {
    CHECK(migrations()[static_cast<std::size_t>(k)].version == k + 1);
    CHECK(std::string(migrations()[static_cast<std::size_t>(k)].sql).find("CREATE") !=
          std::string::npos);
  }
}

TEST_CASE("both dialects have the same versions, PostgreSQL its own files where they differ") {
  const std::vector<Migration>& sqlite = migrations(Dialect::sqlite);
  const std::vector<Migration>& pg = migrations(Dialect::postgresql);
  REQUIRE(pg.size() == sqlite.size());
  for (std::size_t k = 0; k < pg.size(); ++k) {
    CHECK(pg[k].version == sqlite[k].version);
    const std::string name = pg[k].name;
    // Either the shared file or its twin of the same name in migrations/postgresql/.
    CHECK((name == sqlite[k].name || name == "postgresql/" + std::string(sqlite[k].name)));
    CHECK(std::string(pg[k].sql).find(") STRICT") == std::string::npos);  // SQLite's only
    CHECK(std::string(pg[k].sql).find("PRIMARY KEY AUTOINCREMENT") == std::string::npos);
  }
  CHECK(std::string(pg[0].name) == "postgresql/001_jobs.sql");
}

TEST_CASE("an empty database migrates to the latest version") {
  TempDir dir;
  {
    Connection db(dir.file("a.db"), false, 1000);
    CHECK(db.user_version() == 0);
    CHECK(migrate(db) == latest_schema_version());
    CHECK(db.user_version() == latest_schema_version());
    CHECK(has_object(db, "table", "jobs"));
    CHECK(has_object(db, "table", "results"));
    CHECK(has_object(db, "index", "jobs_status_seq"));
    CHECK(migrate(db) == 0);  // idempotent
  }
  SqliteStore store(dir.file("a.db"), 1);
  CHECK(store.schema_version() == latest_schema_version());
}

TEST_CASE("a database at every earlier version migrates to the latest, keeping its rows") {
  for (int from = 0; from < latest_schema_version(); ++from) {
    CAPTURE(from);
    TempDir dir;
    {
      Connection db(dir.file("v.db"), false, 1000);
      CHECK(migrate(db, from) == from);
      CHECK(db.user_version() == from);
      if (from >= 1) insert_job(db, "00000000000000aa");
    }
    SqliteStore store(dir.file("v.db"), 1);  // the service's start-up path
    CHECK(store.schema_version() == latest_schema_version());
    if (from >= 1) {
      const auto row = store.get("00000000000000aa");
      REQUIRE(row);
      CHECK(row->label == "old");
    }
    Connection db(dir.file("v.db"), true, 1000);
    CHECK(has_object(db, "index", "jobs_label_seq"));
    CHECK(has_object(db, "table", "results"));
  }
}

TEST_CASE("a database newer than the binary is refused and left unchanged") {
  TempDir dir;
  {
    Connection db(dir.file("n.db"), false, 1000);
    migrate(db);
    db.exec(("PRAGMA user_version = " + std::to_string(latest_schema_version() + 1)).c_str());
  }
  CHECK_THROWS_AS(SqliteStore(dir.file("n.db"), 1), SchemaTooNew);
  Connection db(dir.file("n.db"), true, 1000);
  CHECK(db.user_version() == latest_schema_version() + 1);
}

TEST_CASE("tables are STRICT and status values are checked") {
  TempDir dir;
  Connection db(dir.file("s.db"), false, 1000);
  migrate(db);
  CHECK_THROWS_AS(db.exec("INSERT INTO jobs (id, status, label, request_json, attempt, created, "
                          "updated) VALUES ('x', 'queued', '', '{}', 'many', 't', 't')"),
                  SqliteError);
  CHECK_THROWS_AS(db.exec("INSERT INTO jobs (id, status, label, request_json, created, updated) "
                          "VALUES ('x', 'sleeping', '', '{}', 't', 't')"),
                  SqliteError);
}

TEST_CASE("a failed transaction changes nothing") {
  TempDir dir;
  Connection db(dir.file("t.db"), false, 1000);
  migrate(db);
  try {
    Transaction tx(db);
    insert_job(db, "00000000000000bb");
    insert_job(db, "00000000000000bb");  // unique id: throws before commit
    tx.commit();
  } catch (const SqliteError&) {
  }
  Statement s = db.prepare("SELECT count(*) FROM jobs");
  s.step();
  CHECK(s.integer(0) == 0);
}

TEST_CASE("the store opens WAL with synchronous FULL") {
  TempDir dir;
  SqliteStore store(dir.file("w.db"), 1);
  Connection db(dir.file("w.db"), true, 1000);
  Statement s = db.prepare("PRAGMA journal_mode");
  s.step();
  CHECK(s.text(0) == "wal");
  Statement f = db.prepare("PRAGMA synchronous");
  f.step();
  CHECK(f.integer(0) == 2);  // FULL
}

TEST_CASE("RFC 3339 timestamps are normalised to fixed-width UTC") {
  CHECK(normalise_rfc3339("2026-03-01T12:00:00Z") == "2026-03-01T12:00:00.000Z");
  CHECK(normalise_rfc3339("2026-03-01T13:30:00.5+01:30") == "2026-03-01T12:00:00.500Z");
  CHECK(normalise_rfc3339("2026-03-01T00:30:00-01:00") == "2026-03-01T01:30:00.000Z");
  CHECK(normalise_rfc3339("2026-03-01") == "2026-03-01T00:00:00.000Z");
  for (const char* bad :
       {"", "yesterday", "2026-02-30T00:00:00Z", "2026-03-01T12:00:00", "2026-13-01T00:00:00Z",
        "2026-03-01T12:00:00Zjunk", "2026-03-01T25:00:00Z"})
    CHECK_MESSAGE(!normalise_rfc3339(bad), bad);
  const std::string now = now_rfc3339();
  CHECK(now.size() == 24);
  CHECK(normalise_rfc3339(now) == now);
}

TEST_CASE("job ids are 16 hex digits and distinct, other strings are not ids") {
  std::set<std::string> ids;
  for (int k = 0; k < 1000; ++k) {
    const std::string id = new_job_id();
    CHECK(is_job_id(id));
    ids.insert(id);
  }
  CHECK(ids.size() == 1000);
  for (const char* bad : {"", "0123456789abcde", "0123456789abcdeF", "0123456789abcdef0",
                          "../../etc/passwd", "0123456789abcde'"})
    CHECK_FALSE(is_job_id(bad));
}

TEST_CASE("cursors round-trip and a changed cursor is refused") {
  for (const std::int64_t seq : {std::int64_t{1}, std::int64_t{42}, std::int64_t{1} << 40}) {
    const std::string c = encode_cursor(seq);
    CHECK(decode_cursor(c) == seq);
    std::string changed = c;
    changed[5] = changed[5] == '0' ? '1' : '0';
    CHECK_FALSE(decode_cursor(changed));
  }
  CHECK_FALSE(decode_cursor("nonsense"));
  CHECK_FALSE(decode_cursor(""));
}

TEST_CASE("the content hash is FNV-1a 64-bit") {
  // The published test vectors of FNV-1a 64 (offset basis for the empty input).
  CHECK(fnv1a_hex("") == "cbf29ce484222325");
  CHECK(fnv1a_hex("a") == "af63dc4c8601ec8c");
  CHECK(fnv1a_hex("foobar") == "85944171f73967e8");
  CHECK(lower_hex(0xabc, 6) == "000abc");
  CHECK(lower_hex(0x12345, 4) == "2345");  // the low digits only
}
