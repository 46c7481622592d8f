#include "server/sqlite.hpp"

#include <sqlite3.h>

#include <string>

namespace shearbox::server {

namespace {

[[noreturn]] void fail(sqlite3* db, int code, std::string_view context) {
  std::string m(context);
  m += ": ";
  m += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  throw SqliteError(code, m);
}

}  // namespace

Connection::Connection(const std::string& path, bool read_only, int busy_timeout_ms) {
  // Readers are opened read-write but set query_only: a SQLITE_OPEN_READONLY connection can fail
  // on a WAL database whose -shm file it may not create.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw SqliteError(rc, "opening database '" + path + "': " + msg);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  // journal_mode must be set outside a transaction; WAL is a property of the file, set by the
  // writer, which opens first.
  if (!read_only) exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec("PRAGMA foreign_keys=ON");
  if (read_only) exec("PRAGMA query_only=1");
}

Connection::~Connection() {
  // All statements are RAII-finalised before their connection goes, so close_v2 closes at once.
  sqlite3_close_v2(db_);
}

void Connection::exec(const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string m = err != nullptr ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw SqliteError(rc, std::string("executing SQL: ") + m);
  }
}

Statement Connection::prepare(std::string_view sql) { return Statement(db_, sql); }

std::int64_t Connection::user_version() {
  Statement s(db_, "PRAGMA user_version");
  s.step();
  return s.integer(0);
}

std::int64_t Connection::changes() const { return sqlite3_changes64(db_); }

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  const int rc = sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK) fail(db, rc, "preparing SQL");
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement::Statement(Statement&& o) noexcept : db_(o.db_), stmt_(o.stmt_) { o.stmt_ = nullptr; }

Statement& Statement::bind(int k, std::string_view text) {
  const int rc =
      sqlite3_bind_text(stmt_, k, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) fail(db_, rc, "binding a parameter");
  return *this;
}

Statement& Statement::bind(int k, std::int64_t v) {
  const int rc = sqlite3_bind_int64(stmt_, k, v);
  if (rc != SQLITE_OK) fail(db_, rc, "binding a parameter");
  return *this;
}

Statement& Statement::bind(int k, double v) {
  const int rc = sqlite3_bind_double(stmt_, k, v);
  if (rc != SQLITE_OK) fail(db_, rc, "binding a parameter");
  return *this;
}

Statement& Statement::bind_null(int k) {
  const int rc = sqlite3_bind_null(stmt_, k);
  if (rc != SQLITE_OK) fail(db_, rc, "binding a parameter");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, rc, "running SQL");
}

bool Statement::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p != nullptr ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n))
                      : std::string();
}

std::optional<std::string> Statement::text_or_null(int col) const {
  if (is_null(col)) return std::nullopt;
  return text(col);
}

std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }

double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }

std::optional<double> Statement::real_or_null(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}

Transaction::Transaction(Connection& c) : c_(c) { c_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (done_) return;
  try {
    c_.exec("ROLLBACK");
  } catch (const SqliteError&) {
    // The transaction may already have been rolled back by SQLite itself (e.g. on SQLITE_FULL).
  }
}

void Transaction::commit() {
  c_.exec("COMMIT");
  done_ = true;
}

}  // namespace shearbox::server
