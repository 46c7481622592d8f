// Thin RAII over the sqlite3 C API: a connection, a prepared statement, an IMMEDIATE
// transaction. SQL text is only ever a constant; values go in through bind() (prepared
// statements only). Errors throw SqliteError with SQLite's message and the statement.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace shearbox::server {

class SqliteError : public std::runtime_error {
 public:
  SqliteError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

class Statement;

class Connection {
 public:
  // Opens (creating if needed) the database file, sets WAL, synchronous=FULL, foreign keys and
  // the busy timeout. `read_only` connections refuse writes (PRAGMA query_only).
  Connection(const std::string& path, bool read_only, int busy_timeout_ms);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs constant SQL without parameters (PRAGMAs, DDL of migrations, BEGIN/COMMIT).
  void exec(const char* sql);
  Statement prepare(std::string_view sql);
  std::int64_t user_version();
  std::int64_t changes() const;
  sqlite3* handle() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(Statement&& o) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;

  // Parameters are numbered from 1, as in SQLite.
  Statement& bind(int k, std::string_view text);
  Statement& bind(int k, const char* text) { return bind(k, std::string_view(text)); }
  Statement& bind(int k, const std::string& text) { return bind(k, std::string_view(text)); }
  Statement& bind(int k, std::int64_t v);
  Statement& bind(int k, int v) { return bind(k, static_cast<std::int64_t>(v)); }
  Statement& bind(int k, double v);
  Statement& bind_null(int k);
  template <class T>
  Statement& bind(int k, const std::optional<T>& v) {
    return v ? bind(k, *v) : bind_null(k);
  }

  // True while there is a row; false when done. Throws on error.
  bool step();
  // Runs a statement that returns no rows.
  void run() {
    while (step()) {
    }
  }

  bool is_null(int col) const;
  std::string text(int col) const;
  std::optional<std::string> text_or_null(int col) const;
  std::int64_t integer(int col) const;
  double real(int col) const;
  std::optional<double> real_or_null(int col) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE on construction (takes the write lock at once, so a read-then-write
// transaction cannot fail with SQLITE_BUSY half-way); ROLLBACK unless commit() was called.
class Transaction {
 public:
  explicit Transaction(Connection& c);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace shearbox::server
