// The result of a job as one schema for the command line, the API, CSV and the database:
// parameters and curves named exactly as MODEL.md §9.
#pragma once

#include <optional>
#include <ostream>

#include <nlohmann/json.hpp>

#include "analysis/bands.hpp"
#include "analysis/boundary.hpp"
#include "analysis/window_peak.hpp"
#include "analysis/window_series.hpp"
#include "api/job_spec.hpp"
#include "engine/direct_shear.hpp"

namespace shearbox {

// The curves as named columns with units (MODEL.md §9 order); NaN marks a value that is
// undefined at a record (e.g. a dilation angle where the increment has no shear).
struct CurveColumn {
  std::string name, unit;
  std::vector<double> values;
};
using CurveTable = std::vector<CurveColumn>;

struct JobResult {
  std::vector<BoundaryPoint> curves;
  CurveTable table;                  // boundary columns, then window and fabric columns if on
  std::vector<WindowRecord> window;  // empty when the window analyses are off
  std::vector<BandSnapshot> bands;   // per snapshot, when analysis.bands
  BoundaryParameters boundary;
  std::optional<WindowParameters> window_parameters;  // when analysis.window
  std::optional<BandSummary> band_summary;            // when analysis.bands
  nlohmann::json parameters;  // MODEL.md §9 `parameters`, each name as listed there
  nlohmann::json bands_doc;   // the /bands document; null when not computed
  nlohmann::json fields;      // null when not computed
  nlohmann::json columns;     // null when not computed
  nlohmann::json fabric;      // contact fabric at the window's peak (rose diagrams); null if off
};

// The evaluations of the run (analysis/evaluation.hpp) and their documents. `window` holds the
// window measurements of the run when the spec asked for them (else null); `threads`, the
// threads the run used, is a parameter when given.
JobResult analyse(const JobSpec& spec, const DirectShearResult& run,
                  const WindowRecorder* window = nullptr,
                  std::optional<int> threads = std::nullopt);

// {"columns": {name: [values...]}, "units": {name: unit}} in MODEL.md §9 column order.
nlohmann::json curves_json(const CurveTable& table);
// CSV with a header row naming each column and its unit, e.g. `displacement_mm`; undefined
// values are empty cells.
void write_curves_csv(std::ostream& out, const CurveTable& table);
// Units of the parameters (name -> unit, api/parameter_list.hpp), for the API's parameter
// documents.
const nlohmann::json& parameter_units();

}  // namespace shearbox
