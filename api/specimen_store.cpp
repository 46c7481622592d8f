#include "specimen_store.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace shearbox {

namespace fs = std::filesystem;

namespace {
// FNV-1a, 64 bits: a file name, not a security boundary (the file holds the whole key, which
// load() compares).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
constexpr const char* kSuffix = ".specimen";
}  // namespace

DirectorySpecimenCache::DirectorySpecimenCache(fs::path dir, std::size_t max_entries)
    : dir_(std::move(dir)), max_entries_(std::max<std::size_t>(1, max_entries)) {
  fs::create_directories(dir_);
}

fs::path DirectorySpecimenCache::path_for(const std::string& key) const {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(fnv1a(key)));
  return dir_ / (std::string(name) + kSuffix);
}

std::optional<SpecimenCheckpoint> DirectorySpecimenCache::load(const std::string& key) {
  const fs::path path = path_for(key);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string bytes;
  if (in) {
    bytes.resize(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())));
    in.seekg(0);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  if (!in) {
    ++misses_;
    return std::nullopt;
  }
  auto c = decode_checkpoint(bytes);
  if (!c || c->key != key) {  // unreadable, or another key with the same hash
    ++misses_;
    return std::nullopt;
  }
  std::error_code ec;
  fs::last_write_time(path, fs::file_time_type::clock::now(), ec);  // recently used
  ++hits_;
  return c;
}

void DirectorySpecimenCache::store(const SpecimenCheckpoint& checkpoint) {
  const fs::path path = path_for(checkpoint.key);
  fs::path temp;
  {
    std::lock_guard lock(mutex_);
    temp = dir_ / (path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                   std::to_string(temp_counter_++));
  }
  const std::string bytes = encode_checkpoint(checkpoint);
  std::error_code ec;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      fs::remove(temp, ec);
      ++failures_;
      return;
    }
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    ++failures_;
    return;
  }
  ++stores_;
  evict();
}

void DirectorySpecimenCache::evict() {
  std::lock_guard lock(mutex_);
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (e.path().extension() == kSuffix) files.emplace_back(e.last_write_time(ec), e.path());
  if (files.size() <= max_entries_) return;
  std::sort(files.begin(), files.end());
  for (std::size_t k = 0; k + max_entries_ < files.size(); ++k) fs::remove(files[k].second, ec);
}

SpecimenStoreStats DirectorySpecimenCache::stats() const {
  return {hits_.load(), misses_.load(), stores_.load(), failures_.load()};
}

}  // namespace shearbox
