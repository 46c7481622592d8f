#include "api/series_spec.hpp"

#include <algorithm>
#include <cstdio>

namespace shearbox {

using json = nlohmann::json;

namespace {

constexpr const char* kStresses = "/normal_stresses_kPa";

// The stresses as given, or the errors that make them unusable.
std::vector<double> read_stresses(const json& request, std::vector<FieldError>& errors) {
  std::vector<double> out;
  if (!request.contains("normal_stresses_kPa")) {
    errors.push_back({kStresses, "required: an array of 3 to 10 distinct normal stresses in kPa"});
    return out;
  }
  const json& v = request["normal_stresses_kPa"];
  if (!v.is_array() || v.size() < kMinSeriesStresses || v.size() > kMaxSeriesStresses) {
    errors.push_back({kStresses, "must be an array of " + std::to_string(kMinSeriesStresses) +
                                     " to " + std::to_string(kMaxSeriesStresses) +
                                     " distinct normal stresses in kPa"});
    return out;
  }
  for (std::size_t k = 0; k < v.size(); ++k) {
    const std::string ptr = std::string(kStresses) + "/" + std::to_string(k);
    if (!v[k].is_number()) {
      errors.push_back({ptr, "must be a number in kPa, got " + v[k].dump()});
      continue;
    }
    const double s = v[k].get<double>();
    if (std::find(out.begin(), out.end(), s) != out.end())
      errors.push_back({ptr,
                        "is given twice; the specimens of a series are sheared at "
                        "different normal stresses"});
    out.push_back(s);
  }
  return out;
}

void add_unique(std::vector<FieldError>& errors, const FieldError& e) {
  const bool seen = std::any_of(errors.begin(), errors.end(), [&](const FieldError& x) {
    return x.pointer == e.pointer && x.message == e.message;
  });
  if (!seen) errors.push_back(e);
}

}  // namespace

SeriesSpec parse_series_spec(const json& request, const JobLimits& limits) {
  if (!request.is_object())
    throw SpecError(std::vector<FieldError>{{"", "the series spec must be a JSON object"}});
  std::vector<FieldError> errors;
  const std::vector<double> stresses = read_stresses(request, errors);
  json base = request;
  base.erase("normal_stresses_kPa");
  if (base.contains(json::json_pointer("/test/normal_stress_kPa")))
    errors.push_back({"/test/normal_stress_kPa",
                      "must not be given in a series; give the stresses in normal_stresses_kPa"});
  if (!errors.empty()) throw SpecError(std::move(errors));

  std::vector<double> sorted = stresses;
  std::sort(sorted.begin(), sorted.end());
  SeriesSpec series;
  for (const double s : sorted) {
    json one = base;
    one["test"]["normal_stress_kPa"] = s;
    try {
      series.jobs.push_back(parse_job_spec(one, limits));
    } catch (const SpecError& e) {
      // Point a stress's own errors at the entry the client wrote.
      const std::size_t k = static_cast<std::size_t>(
          std::find(stresses.begin(), stresses.end(), s) - stresses.begin());
      for (FieldError f : e.errors()) {
        if (f.pointer == "/test/normal_stress_kPa")
          f.pointer = std::string(kStresses) + "/" + std::to_string(k);
        add_unique(errors, f);
      }
    }
  }
  if (!errors.empty()) throw SpecError(std::move(errors));
  series.normal_stresses_kPa = sorted;
  series.preset = series.jobs.front().preset;
  series.label = series.jobs.front().label;
  return series;
}

json to_json(const SeriesSpec& series) {
  json j = to_json(series.jobs.front());
  j["test"].erase("normal_stress_kPa");
  j["normal_stresses_kPa"] = series.normal_stresses_kPa;
  return j;
}

std::string stress_folder_name(double normal_stress_kPa) {
  char text[48];
  std::snprintf(text, sizeof text, "%.10gkPa", normal_stress_kPa);
  return text;
}

}  // namespace shearbox
