#include "server/content_hash.hpp"

namespace shearbox::server {

std::uint64_t fnv1a(std::string_view data) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : data) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

std::string fnv1a_hex(std::string_view data) { return lower_hex(fnv1a(data), 16); }

std::string lower_hex(std::uint64_t v, int width) {
  std::string s(static_cast<std::size_t>(width), '0');
  for (int k = width - 1; k >= 0; --k) {
    s[static_cast<std::size_t>(k)] = "0123456789abcdef"[v & 0xf];
    v >>= 4;
  }
  return s;
}

}  // namespace shearbox::server
