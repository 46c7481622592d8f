#include "server/history_cursor.hpp"

#include <charconv>

#include "server/content_hash.hpp"

namespace shearbox::server {

std::string encode_cursor(std::int64_t seq) {
  std::string cursor = "c";
  cursor += lower_hex(static_cast<std::uint64_t>(seq), 12);
  const std::string check = lower_hex(fnv1a(cursor) & 0xffff, 4);
  cursor += check;
  return cursor;
}

std::optional<std::int64_t> decode_cursor(std::string_view c) {
  if (c.size() != 17 || c[0] != 'c') return std::nullopt;
  const std::string_view body = c.substr(0, 13);
  if (lower_hex(fnv1a(body) & 0xffff, 4) != c.substr(13)) return std::nullopt;
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(body.data() + 1, body.data() + body.size(), v, 16);
  if (ec != std::errc() || p != body.data() + body.size()) return std::nullopt;
  return static_cast<std::int64_t>(v);
}

}  // namespace shearbox::server
