// The one path from a validated job spec to its stored result, shared by `shearbox run` and the
// service's workers (one code path for the server and the command line: what one accepts the
// other accepts).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
#include "engine/checkpoint.hpp"
#include "engine/run_control.hpp"

namespace shearbox {

// Everything a finished job stores and serves. Sections of analyses that were switched off in
// the spec are null.
struct JobOutput {
  nlohmann::json parameters;       // MODEL.md §9 names -> values
  nlohmann::json parameter_units;  // name -> unit
  nlohmann::json curves;           // {"columns": {name: [..]}, "units": {name: unit}}
  std::string curves_csv;          // the same curves, header row with units in the names
  nlohmann::json bands;            // shear band results (issue 4), null when not computed
  nlohmann::json fields;           // array of strain-field snapshots, null when not computed
  nlohmann::json columns;          // array of marked-column profiles per snapshot
  nlohmann::json fabric;           // contact fabric at peak (binned data and fits), or null
};

// A run that ended without a result: an RFC 9457 problem document saying why (numerical
// instability with quantity/value/limit/step, a stage that did not finish, an invalid setup).
class JobFailed : public std::runtime_error {
 public:
  explicit JobFailed(nlohmann::json problem);
  const nlohmann::json& problem() const { return problem_; }

 private:
  nlohmann::json problem_;
};

// Runs the job. `threads_override` > 0 replaces numerics.threads (the service's
// --threads-per-job). Returns nothing when cancelled through `control.cancel`; throws JobFailed
// when the run fails. Reports Stage::analysing through control.on_progress at the end.
// With a cache the consolidated specimen is looked up and stored there (the results are the
// same either way; the parameter specimen_from_cache says which happened).
std::optional<JobOutput> run_job(const JobSpec& spec, const RunControl& control,
                                 int threads_override = 0, SpecimenCache* cache = nullptr);

// Records on each side of a record over which its window strain increment is taken.
std::size_t increment_half_records(double record_interval_mm);

// {"spec", "parameters", "parameter_units", "curves", "bands", "fields", "columns",
// "fabric"}: result.json.
nlohmann::json result_document(const JobSpec& spec, const JobOutput& output);

}  // namespace shearbox
