// A fixed set of database connections, each lent to one caller at a time for the length of one
// store function: SQLite's reader connections (sqlite_store.hpp) and PostgreSQL's connections
// (pg_store.hpp). A caller waits while every connection is lent.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

namespace shearbox::server {

template <class Connection>
class ConnectionPool {
 public:
  // A lent connection; it goes back to the pool when the lease ends.
  class Lease {
   public:
    Lease(ConnectionPool& pool, Connection* c) : pool_(pool), c_(c) {}
    ~Lease() {
      if (c_) pool_.give_back(c_);
    }
    Lease(Lease&& other) noexcept : pool_(other.pool_), c_(other.c_) { other.c_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    Connection& operator*() { return *c_; }
    Connection* operator->() { return c_; }

   private:
    ConnectionPool& pool_;
    Connection* c_;
  };

  // Before any lease: the pool owns the connection from here on.
  void add(std::unique_ptr<Connection> c) {
    free_.push_back(c.get());
    all_.push_back(std::move(c));
  }
  Connection& first() { return *all_.front(); }
  Lease lease() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return !free_.empty(); });
    Connection* c = free_.back();
    free_.pop_back();
    return Lease(*this, c);
  }

 private:
  void give_back(Connection* c) {
    {
      std::lock_guard lock(mutex_);
      free_.push_back(c);
    }
    cv_.notify_one();
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<Connection>> all_;
  std::vector<Connection*> free_;
};

}  // namespace shearbox::server
