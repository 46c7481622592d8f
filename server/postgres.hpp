// Thin RAII over libpq: a connection, a result, a transaction. SQL text is only ever a constant;
// values go in as text parameters ($1, $2, ...) of PQexecParams, never spliced into the SQL.
// Errors throw PgError with PostgreSQL's message and its SQLSTATE.
#pragma once

#include <charconv>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct pg_conn;
struct pg_result;

namespace shearbox::server {

class PgError : public std::runtime_error {
 public:
  PgError(std::string sqlstate, const std::string& what)
      : std::runtime_error(what), sqlstate_(std::move(sqlstate)) {}
  // The five-character SQLSTATE ("23505" unique violation, ...); empty when the connection broke.
  const std::string& sqlstate() const { return sqlstate_; }
  // Worth a retry by the client: the connection broke or could not be made (no SQLSTATE, class
  // 08), the server is shutting down (57P01-57P03), or the transaction lost a lock conflict
  // (40001 serialization failure, 40P01 deadlock, 55P03 lock not available).
  bool transient() const {
    return sqlstate_.empty() || sqlstate_.rfind("08", 0) == 0 || sqlstate_ == "40001" ||
           sqlstate_ == "40P01" || sqlstate_ == "55P03" || sqlstate_.rfind("57P0", 0) == 0;
  }

 private:
  std::string sqlstate_;
};

// A parameter in libpq's text format; nullopt is SQL NULL.
using PgParam = std::optional<std::string>;
inline PgParam pg_param(const std::string& v) { return v; }
inline PgParam pg_param(const char* v) { return std::string(v); }
inline PgParam pg_param(std::int64_t v) { return std::to_string(v); }
inline PgParam pg_param(int v) { return std::to_string(v); }
// The shortest text that reads back as the same double (std::to_chars), so a value stored and
// read again is bit-identical, as with SQLite's REAL.
inline PgParam pg_param(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}
template <class T>
PgParam pg_param(const std::optional<T>& v) {
  return v ? pg_param(*v) : PgParam();
}

class PgResult {
 public:
  explicit PgResult(pg_result* r) : r_(r) {}
  ~PgResult();
  PgResult(PgResult&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;
  PgResult& operator=(PgResult&&) = delete;

  int rows() const;
  // Rows changed by an INSERT, UPDATE or DELETE.
  std::int64_t affected() const;
  bool is_null(int row, int col) const;
  std::string text(int row, int col) const;

 private:
  pg_result* r_;
};

// One row of a result, with the accessors of the SQLite Statement (sqlite.hpp), so one row
// mapping (store_rows.hpp) reads both.
class PgRow {
 public:
  PgRow(const PgResult& r, int row) : r_(r), row_(row) {}
  bool is_null(int col) const { return r_.is_null(row_, col); }
  std::string text(int col) const { return r_.text(row_, col); }
  std::optional<std::string> text_or_null(int col) const;
  std::int64_t integer(int col) const;
  double real(int col) const;
  std::optional<double> real_or_null(int col) const;

 private:
  const PgResult& r_;
  int row_;
};

class PgConnection {
 public:
  // Connects to a postgresql:// URL (libpq's connection URI; connect_timeout 10 s and
  // application_name shearbox unless it says otherwise); throws PgError if it cannot.
  explicit PgConnection(const std::string& url);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Constant SQL without parameters; may hold several statements (migrations, BEGIN/COMMIT).
  void exec(const char* sql);
  // One statement with text parameters $1..$n.
  PgResult query(const char* sql, const std::vector<PgParam>& params = {});
  template <class... A>
  PgResult run(const char* sql, const A&... args) {
    return query(sql, {pg_param(args)...});
  }
  // The payloads of the notifications of the channels this connection LISTENs to, waiting up to
  // `timeout_ms` for the first (empty when none came); throws PgError when the connection broke.
  std::vector<std::string> wait_for_notifications(int timeout_ms);
  // Reconnects a connection that broke (the server restarted, a network blip); true if it is up.
  bool ensure_ok();

 private:
  pg_conn* c_ = nullptr;
};

// BEGIN on construction; ROLLBACK unless commit() was called.
class PgTransaction {
 public:
  explicit PgTransaction(PgConnection& c) : c_(c) { c_.exec("BEGIN"); }
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  void commit();

 private:
  PgConnection& c_;
  bool done_ = false;
};

// A libpq connection URI names PostgreSQL (postgresql:// or postgres://); anything else is a
// SQLite file path.
bool is_postgresql_url(const std::string& db);

}  // namespace shearbox::server
