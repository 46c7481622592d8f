// Every evaluation of a finished run (MODEL.md §6-§8) as values: the boundary curves and
// parameters, the energy terms, the window's parameters, the strain fields and bands of the
// snapshots and the marked columns. api/result_json maps them to the result's documents.
#pragma once

#include <optional>
#include <vector>

#include "analysis/bands.hpp"
#include "analysis/boundary.hpp"
#include "analysis/energy_curves.hpp"
#include "analysis/marked_columns.hpp"
#include "analysis/window_peak.hpp"
#include "analysis/window_series.hpp"
#include "engine/direct_shear.hpp"

namespace shearbox {

// What to evaluate, and the geometry it needs (unit: m), from the job spec's `analysis`.
struct EvaluationOptions {
  double box_length = 0.0, thickness = 0.0, d50 = 0.0;
  bool window = false;      // the window's parameters (MODEL.md §7.1, §7.3)
  bool anisotropy = false;  // the fabric at the window's peak (MODEL.md §7.4)
  bool strain_field = false, bands = false;
  double grid_dx = 0.0, grid_dy = 0.0, window_height = 0.0;
};

struct Evaluation {
  std::vector<BoundaryPoint> curves;  // per record (MODEL.md §6)
  std::vector<EnergyPoint> energy;    // per record (MODEL.md §8)
  BoundaryParameters boundary;
  // The window's records, when they were measured at every record of the run.
  std::optional<std::vector<WindowRecord>> window;
  std::optional<WindowParameters> window_parameters;  // with options.window and records
  std::vector<StrainFieldSnapshot> fields;            // per snapshot, with options.strain_field
  std::vector<BandSnapshot> bands;                    // per snapshot, with options.bands
  std::optional<BandSummary> band_summary;            // with options.bands
  std::vector<MarkedColumns> columns;                 // per snapshot
};

// `window`: the window records measured during the run, or null.
Evaluation evaluate(const DirectShearResult& run, const EvaluationOptions& options,
                    const std::vector<WindowRecord>* window);

}  // namespace shearbox
