// What the store's files (store.cpp, series_store.cpp) share: the jobs table's row mapping and
// the reader lease; not for use outside the store.
#pragma once

#include <mutex>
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

namespace shearbox::server {

// A reader connection borrowed from the pool for the length of one query function.
class Store::Lease {
 public:
  Lease(Store& s, Connection* c) : s_(s), c_(c) {}
  ~Lease() {
    {
      std::lock_guard lock(s_.pool_mutex_);
      s_.free_.push_back(c_);
    }
    s_.pool_cv_.notify_one();
  }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Connection& operator*() { return *c_; }
  Connection* operator->() { return c_; }

 private:
  Store& s_;
  Connection* c_;
};

}  // namespace shearbox::server
