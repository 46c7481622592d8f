// RFC 3339 UTC timestamps: the service's times in rows, documents and the history filters.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace shearbox::server {

// "2026-12-13T18:00:00.123Z": UTC, millisecond precision, fixed width, so that comparing the
// text compares the times (the history filters do this in SQL).
std::string format_rfc3339(std::chrono::system_clock::time_point t);
std::string now_rfc3339();
// Accepts RFC 3339 date-times with a Z or +hh:mm offset and optional fraction (also a bare date
// YYYY-MM-DD as midnight UTC); returns the normalised form above, or nothing if invalid.
std::optional<std::string> normalise_rfc3339(std::string_view text);

}  // namespace shearbox::server
