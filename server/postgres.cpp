#include "server/postgres.hpp"

#include <libpq-fe.h>
#include <spdlog/spdlog.h>

#include <poll.h>

#include <cerrno>
#include <cstdlib>

namespace shearbox::server {

namespace {

std::string message_of(pg_conn* c) {
  std::string m = c != nullptr ? PQerrorMessage(c) : "out of memory";
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

// Server notices ("relation already exists, skipping") go to the log, not to stderr.
void log_notice(void*, const char* message) { spdlog::debug("postgresql notice={}", message); }

// Throws unless the result is a success; returns it otherwise.
PgResult checked(pg_conn* c, pg_result* r, const char* sql) {
  PgResult out(r);
  const ExecStatusType st = r != nullptr ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return out;
  const char* state = r != nullptr ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string first_line(sql);
  first_line = first_line.substr(0, first_line.find('\n'));
  std::string m = r != nullptr ? PQresultErrorMessage(r) : message_of(c);
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  throw PgError(state != nullptr ? state : "",
                "running SQL: " + m + " (in: " + first_line.substr(0, 80) + ")");
}

}  // namespace

PgResult::~PgResult() { PQclear(r_); }

int PgResult::rows() const { return PQntuples(r_); }

std::int64_t PgResult::affected() const {
  const char* n = PQcmdTuples(r_);
  return n != nullptr && *n != '\0' ? std::strtoll(n, nullptr, 10) : 0;
}

bool PgResult::is_null(int row, int col) const { return PQgetisnull(r_, row, col) == 1; }

std::string PgResult::text(int row, int col) const {
  return {PQgetvalue(r_, row, col), static_cast<std::size_t>(PQgetlength(r_, row, col))};
}

std::optional<std::string> PgRow::text_or_null(int col) const {
  if (is_null(col)) return std::nullopt;
  return text(col);
}

std::int64_t PgRow::integer(int col) const { return std::strtoll(text(col).c_str(), nullptr, 10); }

// float8 in text: PostgreSQL 12+ sends the shortest exact form (extra_float_digits = 1).
double PgRow::real(int col) const { return std::strtod(text(col).c_str(), nullptr); }

std::optional<double> PgRow::real_or_null(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}

PgConnection::PgConnection(const std::string& url) {
  // Defaults first, the URL last: a later key word wins, so the URL's own connect_timeout or
  // application_name override these. Without a timeout, an unreachable host would hold the
  // start for the system's TCP timeout (minutes).
  const char* keywords[] = {"connect_timeout", "application_name", "dbname", nullptr};
  const char* values[] = {"10", "shearbox", url.c_str(), nullptr};
  c_ = PQconnectdbParams(keywords, values, 1);
  if (c_ == nullptr || PQstatus(c_) != CONNECTION_OK) {
    const std::string m = message_of(c_);
    PQfinish(c_);
    c_ = nullptr;
    // The URL may hold a password: name the failure, not the URL.
    throw PgError("", "connecting to PostgreSQL: " + m);
  }
  PQsetNoticeProcessor(c_, log_notice, nullptr);
}

PgConnection::~PgConnection() { PQfinish(c_); }

void PgConnection::exec(const char* sql) { checked(c_, PQexec(c_, sql), sql); }

PgResult PgConnection::query(const char* sql, const std::vector<PgParam>& params) {
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const PgParam& p : params) values.push_back(p ? p->c_str() : nullptr);
  return checked(c_,
                 PQexecParams(c_, sql, static_cast<int>(values.size()), nullptr, values.data(),
                              nullptr, nullptr, 0),
                 sql);
}

std::vector<std::string> PgConnection::wait_for_notifications(int timeout_ms) {
  std::vector<std::string> out;
  const auto drain = [&] {
    while (PGnotify* n = PQnotifies(c_)) {
      out.emplace_back(n->extra);
      PQfreemem(n);
    }
  };
  drain();  // some may have come with an earlier result
  if (!out.empty()) return out;
  const int fd = PQsocket(c_);
  if (fd < 0) throw PgError("", "the LISTEN connection is closed");
  pollfd p{fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) throw PgError("", "poll on the LISTEN connection failed");
  if (ready > 0 && PQconsumeInput(c_) == 0) throw PgError("", message_of(c_));
  drain();
  return out;
}

bool PgConnection::ensure_ok() {
  if (PQstatus(c_) == CONNECTION_OK) return true;
  PQreset(c_);
  return PQstatus(c_) == CONNECTION_OK;
}

PgTransaction::~PgTransaction() {
  if (done_) return;
  try {
    c_.exec("ROLLBACK");
  } catch (const PgError&) {
    // A broken connection has no transaction left to roll back.
  }
}

void PgTransaction::commit() {
  c_.exec("COMMIT");
  done_ = true;
}

bool is_postgresql_url(const std::string& db) {
  return db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0;
}

}  // namespace shearbox::server
