// FNV-1a 64-bit, the service's content hash: it detects a changed body under a repeated
// Idempotency-Key (where the full text is compared as well), tags answers (ETag) and checks
// history cursors. Not cryptographic: nothing relies on it against an adversary.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace shearbox::server {

std::uint64_t fnv1a(std::string_view data);
// fnv1a() as 16 lower-case hex digits.
std::string fnv1a_hex(std::string_view data);
// The low `width` hex digits of v, lower-case and zero-padded: the text form of the hash, of ids
// and of cursors.
std::string lower_hex(std::uint64_t v, int width);

}  // namespace shearbox::server
