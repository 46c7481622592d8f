// A test series (issue 25, POST /v1/series): one base job spec and the normal stresses
// its specimens are sheared at, as a laboratory runs it (ASTM D3080, ISO 17892-10: three or
// more specimens of one material). Shared by `shearbox series` and the service, so what one
// accepts the other accepts.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"

namespace shearbox {

// [choice] 3 to 10 stresses: three is the standards' minimum (and the fit's, analysis/
// envelope.hpp); ten bounds the jobs one request can queue.
inline constexpr std::size_t kMinSeriesStresses = 3;
inline constexpr std::size_t kMaxSeriesStresses = 10;

struct SeriesSpec {
  std::optional<std::string> preset;
  std::string label;                        // the request's, else the base spec's
  std::vector<double> normal_stresses_kPa;  // ascending, distinct
  std::vector<JobSpec> jobs;                // one per stress, in the same order
};

// Validates a series request: the fields of a job spec (preset and/or fields, `label`) without
// test.normal_stress_kPa, plus `normal_stresses_kPa`. Each stress is checked as the job it
// makes (range, particle and run-time limits); an error of a stress points at
// /normal_stresses_kPa/k. Throws SpecError listing every offending field.
SeriesSpec parse_series_spec(const nlohmann::json& request, const JobLimits& limits = {});

// The normalised request: the base spec with every default filled in (no
// test.normal_stress_kPa), `normal_stresses_kPa` ascending and `label`. Equal requests give
// equal text (the idempotency rule).
nlohmann::json to_json(const SeriesSpec& series);

// "100kPa", "250.5kPa": the folder name of a stress in `shearbox series --out`.
std::string stress_folder_name(double normal_stress_kPa);

}  // namespace shearbox
