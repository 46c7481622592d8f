// A SpecimenCache kept as files in one directory: one file per specimen, named by a hash of its
// key and holding the whole key, written to a temporary name and renamed (a reader never sees a
// partial file, a crash leaves at most a stray temporary). The least recently used files beyond
// `max_entries` are removed. Shared by `shearbox run --specimen-cache` and the service's workers.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>

#include "engine/checkpoint.hpp"

namespace shearbox {

struct SpecimenStoreStats {
  std::int64_t hits = 0, misses = 0, stores = 0, failures = 0;
};

class DirectorySpecimenCache final : public SpecimenCache {
 public:
  // Creates the directory if needed (throws std::filesystem::filesystem_error when it cannot).
  DirectorySpecimenCache(std::filesystem::path dir, std::size_t max_entries);
  std::optional<SpecimenCheckpoint> load(const std::string& key) override;
  void store(const SpecimenCheckpoint& checkpoint) override;
  SpecimenStoreStats stats() const;
  const std::filesystem::path& directory() const { return dir_; }
  // The file a key is kept in.
  std::filesystem::path path_for(const std::string& key) const;

 private:
  void evict();
  std::filesystem::path dir_;
  std::size_t max_entries_;
  std::mutex mutex_;  // eviction and the counter of temporary names
  std::uint64_t temp_counter_ = 0;
  std::atomic<std::int64_t> hits_{0}, misses_{0}, stores_{0}, failures_{0};
};

}  // namespace shearbox
