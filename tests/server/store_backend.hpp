// The back end the storage suite (test_store.cpp) runs against, chosen by the environment:
// SQLite (a file in a temp folder) by default; PostgreSQL when SHEARBOX_TEST_PG_URL_FILE names
// the url file of the throw-away cluster (scripts/pg-test-cluster, ctest's `postgresql`
// fixture). Each TestDatabase is a fresh, empty database: on PostgreSQL a database of its own,
// created on the cluster and dropped at the end, so cases can run side by side.
#pragma once

#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "server/postgres.hpp"
#include "server/store.hpp"
#include "support/temp_dir.hpp"

namespace shearbox::test {

class TestDatabase {
 public:
  TestDatabase() {
    const char* url_file = std::getenv("SHEARBOX_TEST_PG_URL_FILE");
    if (url_file == nullptr || *url_file == '\0') {
      db_ = dir_.file("store.db");
      return;
    }
    std::ifstream in(url_file);
    if (!(in >> admin_url_))
      throw std::runtime_error(std::string("SHEARBOX_TEST_PG_URL_FILE: cannot read ") + url_file +
                               " (is the cluster of scripts/pg-test-cluster running?)");
    std::random_device rd;
    name_ = "shearbox_test_" + std::to_string(rd()) + std::to_string(rd());
    admin().exec(("CREATE DATABASE " + name_).c_str());
    db_ = admin_url_.substr(0, admin_url_.rfind('/') + 1) + name_;
  }
  ~TestDatabase() {
    if (name_.empty()) return;
    try {
      admin().exec(("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)").c_str());
    } catch (const std::exception&) {
      // The cluster is thrown away after the suite anyway.
    }
  }
  TestDatabase(const TestDatabase&) = delete;
  TestDatabase& operator=(const TestDatabase&) = delete;

  bool postgresql() const { return !name_.empty(); }
  // What --db would be: the SQLite file or the postgresql:// URL of this database.
  const std::string& db() const { return db_; }
  std::unique_ptr<server::Store> open(int connections = 2) const {
    return server::open_store(db_, {.connections = connections});
  }

 private:
  server::PgConnection admin() const { return server::PgConnection(admin_url_); }

  TempDir dir_;
  std::string db_, admin_url_, name_;
};

}  // namespace shearbox::test
