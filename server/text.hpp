// Small text formats of the service: RFC 3339 UTC timestamps, job ids, the history cursor and a
// content hash. Pure functions on values.
#pragma once

#include <chrono>
#include <cstdint>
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

// A new job id: 16 lower-case hex digits (64 bits from std::random_device).
std::string new_job_id();
// True for exactly what new_job_id() makes; routes answer 404 for anything else.
bool is_job_id(std::string_view s);

// The history cursor is opaque to clients: "c" followed by the seq in hex, followed by a
// 4-hex-digit check so that a mangled cursor is refused instead of silently restarting.
std::string encode_cursor(std::int64_t seq);
std::optional<std::int64_t> decode_cursor(std::string_view cursor);

// FNV-1a 64-bit, as 16 hex digits (not cryptographic: it detects a changed body under a
// repeated Idempotency-Key, where the full text is compared as well).
std::string fnv1a_hex(std::string_view data);

}  // namespace shearbox::server
