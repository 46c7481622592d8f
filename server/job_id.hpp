// The ids of jobs and series: 16 lower-case hex digits, random, never derived from a request.
#pragma once

#include <string>
#include <string_view>

namespace shearbox::server {

// A new id (64 bits from std::random_device).
std::string new_job_id();
// True for exactly what new_job_id() makes; routes answer 404 for anything else.
bool is_job_id(std::string_view s);

}  // namespace shearbox::server
