#include "analysis/evaluation.hpp"

namespace shearbox {

namespace {

// Strain fields and bands of the snapshots (MODEL.md §7.2, §7.5), against the reference
// configuration at the start of shearing.
void evaluate_snapshots(const DirectShearResult& run, const EvaluationOptions& o, Evaluation& e) {
  if (!(o.strain_field || o.bands) || run.snapshots.empty()) return;
  const GridSpec g = specimen_grid(run.x0, run.y0, run.radius, o.box_length, o.grid_dx, o.grid_dy);
  const StrainGrid grid(g, ParticleState{run.x0, run.y0, run.theta0}, run.radius);
  for (const ShearSnapshot& snap : run.snapshots) {
    StrainFieldSnapshot f =
        strain_field_snapshot(grid, ParticleState{snap.x, snap.y, snap.theta}, snap.displacement);
    if (o.bands) e.bands.push_back(detect_band(f, 0.5 * o.window_height));
    if (o.strain_field) e.fields.push_back(std::move(f));
  }
}

}  // namespace

Evaluation evaluate(const DirectShearResult& run, const EvaluationOptions& o,
                    const std::vector<WindowRecord>* window) {
  Evaluation e;
  e.curves = boundary_curves(run.records, o.box_length, o.thickness);
  e.boundary = boundary_parameters(e.curves);
  e.energy = energy_curves(run.records);
  // The window's columns and parameters need one window record per boundary record.
  if (window && window->size() == e.curves.size()) e.window = *window;
  if (o.window && e.window && !e.window->empty())
    e.window_parameters = window_parameters(*e.window, e.boundary.critical_from_mm, o.anisotropy);
  evaluate_snapshots(run, o, e);
  if (o.bands) e.band_summary = band_summary(e.bands, o.d50);
  for (const ShearSnapshot& snap : run.snapshots) e.columns.push_back(marked_columns(run, snap));
  return e;
}

}  // namespace shearbox
