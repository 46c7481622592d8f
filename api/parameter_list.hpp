// The one list of a result's parameters (MODEL.md §9): each name once, with its unit, whether
// the job's status summary shows it, when it is present and where its value comes from. The
// parameters document, their units, the job summary and the bands document read it.
#pragma once

#include <optional>
#include <span>

#include <nlohmann/json.hpp>

#include "analysis/bands.hpp"
#include "analysis/boundary.hpp"
#include "analysis/window_peak.hpp"
#include "api/job_spec.hpp"
#include "engine/direct_shear.hpp"

namespace shearbox {

// What the parameters are read from: the run, its evaluations and the runner's figures.
struct ParameterInputs {
  const JobSpec& spec;
  const DirectShearResult& run;
  const BoundaryParameters& boundary;
  const WindowParameters* window = nullptr;  // null when the window's parameters were not asked
  const BandSummary* bands = nullptr;        // null when analysis.bands is off
  double analysis_time_s = 0.0;
  std::optional<int> threads;  // the threads the run used, when the runner gives them
};

// When a parameter is present: always, or only with the evaluation it comes from.
enum class ParameterSource { run, window, fabric, bands, runner };

// Where a parameter is shown besides the parameters document: only there, also in the job's
// status document (`summary`), or also in the bands document.
enum class ParameterShown { results, summary, bands_document };

struct ParameterInfo {
  const char* name;
  const char* unit;  // "" for a number without unit, a flag or a text
  ParameterShown shown;
  ParameterSource source;
  nlohmann::json (*value)(const ParameterInputs&);  // null where undefined
};

// In MODEL.md §9's order.
std::span<const ParameterInfo> parameter_list();

// name -> value of every parameter present for these inputs.
nlohmann::json parameters_json(const ParameterInputs& inputs);

}  // namespace shearbox
