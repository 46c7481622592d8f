#include "server/text.hpp"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <random>

namespace shearbox::server {

namespace {

bool digits(std::string_view s, std::size_t pos, std::size_t n, int& out) {
  if (pos + n > s.size()) return false;
  int v = 0;
  for (std::size_t k = pos; k < pos + n; ++k) {
    if (std::isdigit(static_cast<unsigned char>(s[k])) == 0) return false;
    v = v * 10 + (s[k] - '0');
  }
  out = v;
  return true;
}

std::uint64_t fnv1a(std::string_view data) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : data) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(std::uint64_t v, int width) {
  std::string s(static_cast<std::size_t>(width), '0');
  for (int k = width - 1; k >= 0; --k) {
    s[static_cast<std::size_t>(k)] = "0123456789abcdef"[v & 0xf];
    v >>= 4;
  }
  return s;
}

}  // namespace

std::string format_rfc3339(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const auto ms = duration_cast<milliseconds>(t.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms >= 0 ? ms / 1000 : (ms - 999) / 1000);
  const int frac = static_cast<int>(ms - static_cast<long long>(secs) * 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, frac);
  return buf;
}

std::string now_rfc3339() { return format_rfc3339(std::chrono::system_clock::now()); }

std::optional<std::string> normalise_rfc3339(std::string_view s) {
  int year, mon, day, hour = 0, min = 0, sec = 0;
  if (!digits(s, 0, 4, year) || s.size() < 10 || s[4] != '-' || !digits(s, 5, 2, mon) ||
      s[7] != '-' || !digits(s, 8, 2, day))
    return std::nullopt;
  std::size_t pos = 10;
  int millis = 0;
  int offset_min = 0;
  if (s.size() > 10) {
    if ((s[10] != 'T' && s[10] != 't' && s[10] != ' ') || !digits(s, 11, 2, hour) ||
        s.size() < 19 || s[13] != ':' || !digits(s, 14, 2, min) || s[16] != ':' ||
        !digits(s, 17, 2, sec))
      return std::nullopt;
    pos = 19;
    if (pos < s.size() && s[pos] == '.') {
      ++pos;
      int scale = 100, n = 0;
      while (pos < s.size() && std::isdigit(static_cast<unsigned char>(s[pos])) != 0) {
        millis += (s[pos] - '0') * scale;
        scale /= 10;
        ++pos;
        ++n;
      }
      if (n == 0) return std::nullopt;
    }
    if (pos == s.size()) return std::nullopt;  // RFC 3339 requires the offset
    if (s[pos] == 'Z' || s[pos] == 'z') {
      ++pos;
    } else if (s[pos] == '+' || s[pos] == '-') {
      int oh, om;
      if (!digits(s, pos + 1, 2, oh) || pos + 3 >= s.size() || s[pos + 3] != ':' ||
          !digits(s, pos + 4, 2, om) || oh > 23 || om > 59)
        return std::nullopt;
      offset_min = (s[pos] == '+' ? 1 : -1) * (oh * 60 + om);
      pos += 6;
    } else {
      return std::nullopt;
    }
    if (pos != s.size()) return std::nullopt;
  }
  if (mon < 1 || mon > 12 || day < 1 || day > 31 || hour > 23 || min > 59 || sec > 60)
    return std::nullopt;
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = mon - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = min;
  tm.tm_sec = sec;
  const std::time_t t = timegm(&tm);
  if (tm.tm_mday != day) return std::nullopt;  // e.g. February 30th rolled over
  const auto tp = std::chrono::system_clock::from_time_t(t - offset_min * 60) +
                  std::chrono::milliseconds(millis);
  return format_rfc3339(tp);
}

std::string new_job_id() {
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return hex(v, 16);
}

bool is_job_id(std::string_view s) {
  if (s.size() != 16) return false;
  for (const char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

std::string encode_cursor(std::int64_t seq) {
  std::string cursor = "c";
  cursor += hex(static_cast<std::uint64_t>(seq), 12);
  const std::string check = hex(fnv1a(cursor) & 0xffff, 4);
  cursor += check;
  return cursor;
}

std::optional<std::int64_t> decode_cursor(std::string_view c) {
  if (c.size() != 17 || c[0] != 'c') return std::nullopt;
  const std::string_view body = c.substr(0, 13);
  if (hex(fnv1a(body) & 0xffff, 4) != c.substr(13)) return std::nullopt;
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(body.data() + 1, body.data() + body.size(), v, 16);
  if (ec != std::errc() || p != body.data() + body.size()) return std::nullopt;
  return static_cast<std::int64_t>(v);
}

std::string fnv1a_hex(std::string_view data) { return hex(fnv1a(data), 16); }

}  // namespace shearbox::server
