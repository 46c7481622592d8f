// The result of a job as one schema for the command line, the API, CSV and the database:
// parameters and curves named exactly as physics.md §7.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "analysis/boundary.hpp"
#include "api/job_spec.hpp"
#include "engine/direct_shear.hpp"

namespace shearbox {

struct JobResult {
  std::vector<BoundaryPoint> curves;
  BoundaryParameters boundary;
  nlohmann::json parameters;  // physics.md §7 `parameters`, each name as listed there
  nlohmann::json bands;       // null when not computed
  nlohmann::json fields;      // null when not computed
  nlohmann::json columns;     // null when not computed
};

JobResult analyse(const JobSpec& spec, const DirectShearResult& run);

// {"columns": {name: [values...]}, "units": {name: unit}} in physics.md §7 column order.
nlohmann::json curves_json(const std::vector<BoundaryPoint>& curves);
// CSV with a header row naming each column and its unit, e.g. `displacement_mm`.
void write_curves_csv(std::ostream& out, const std::vector<BoundaryPoint>& curves);
// Units of the parameters (name -> unit), for the API's parameter documents.
const nlohmann::json& parameter_units();

}  // namespace shearbox
