// The jobs table's row mapping, shared by the store's files (store.cpp, series_store.cpp); not
// for use outside the store.
#pragma once

#include <string>

#include "server/sqlite.hpp"
#include "server/store.hpp"

namespace shearbox::server::detail {

// "SELECT <every column of JobRow> FROM jobs <tail>".
std::string select_jobs(const char* tail);
JobRow read_job_row(const Statement& s);
// The INSERT of a new job (in the caller's transaction).
void insert_job(Connection& db, const JobRow& row);

}  // namespace shearbox::server::detail
