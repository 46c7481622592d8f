// The history's page cursor (next_cursor, ?cursor=), opaque to clients.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shearbox::server {

// "c", the seq of the page's last row in 12 hex digits, and a 4-hex-digit check so that a
// mangled cursor is refused instead of silently restarting the history.
std::string encode_cursor(std::int64_t seq);
std::optional<std::int64_t> decode_cursor(std::string_view cursor);

}  // namespace shearbox::server
