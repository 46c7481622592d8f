#include "server/job_id.hpp"

#include <cstdint>
#include <random>

#include "server/content_hash.hpp"

namespace shearbox::server {

std::string new_job_id() {
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return lower_hex(v, 16);
}

bool is_job_id(std::string_view s) {
  if (s.size() != 16) return false;
  for (const char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

}  // namespace shearbox::server
