#include "job_runner.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "analysis/relative_density.hpp"
#include "api/problem.hpp"
#include "api/result_json.hpp"
#include "engine/direct_shear.hpp"
#include "engine/errors.hpp"

namespace shearbox {

using json = nlohmann::json;

std::size_t increment_half_records(double record_interval_mm) {
  // MODEL.md §6's +-0.25 mm for the boundary psi, in records; at least one.
  return static_cast<std::size_t>(std::max(1.0, std::round(0.25 / record_interval_mm)));
}

namespace {
// A relative density no preparation reaches at this stress: typed, naming the field, with the
// reachable range in the request's terms (percent).
json out_of_reach_problem(const JobSpec& spec, const PreparationOutOfReach& e) {
  const DensityLimits limits = density_limits(spec.specimen.dmax_over_dmin);
  auto dr = [&](double void_ratio) {
    return std::isfinite(void_ratio) ? json(relative_density_percent(void_ratio, limits))
                                     : json(nullptr);
  };
  std::ostringstream detail;
  detail << "no preparation reaches relative_density " << *spec.specimen.relative_density
         << " % at " << spec.test.normal_stress_kPa << " kPa (within " << kRelativeDensityTolerance
         << " points); the closest was " << relative_density_percent(e.closest(), limits) << " %";
  json p = problem(422, "/problems/preparation-out-of-reach",
                   "The requested density cannot be prepared", detail.str());
  p["errors"] =
      json::array({{{"pointer", "/specimen/relative_density"}, {"detail", detail.str()}}});
  p["closest_relative_density"] = dr(e.closest());
  p["densest_relative_density"] = dr(e.densest());
  p["loosest_relative_density"] = dr(e.loosest());
  return p;
}

json instability_problem(const NumericalInstability& e) {
  json p = problem(500, "/problems/numerical-instability",
                   "The simulation became numerically unstable", e.what());
  p["quantity"] = e.quantity();
  p["value"] = e.value();
  p["limit"] = e.limit();
  p["step"] = e.step();
  return p;
}
}  // namespace

JobFailed::JobFailed(json problem)
    : std::runtime_error(problem.value("detail", std::string("the run failed"))),
      problem_(std::move(problem)) {}

std::optional<JobOutput> run_job(const JobSpec& spec, const RunControl& control,
                                 int threads_override, SpecimenCache* cache) {
  DirectShearSetup setup = to_setup(spec);
  if (threads_override > 0) setup.threads = threads_override;
  // The window measurements ride along with the run only when the spec asks for them.
  std::unique_ptr<WindowRecorder> window;
  const AnalysisSpec& an = spec.analysis;
  if (an.window || an.anisotropy) {
    WindowOptions o;
    o.box_length = setup.box_length;
    o.window_height = an.window_height_mm * 1e-3;
    o.thickness = setup.thickness;
    o.grid_dx = an.grid_dx_mm * 1e-3;
    o.grid_dy = an.grid_dy_mm * 1e-3;
    o.stress_and_strain = an.window;
    o.anisotropy = an.anisotropy;
    o.increment_half_records = increment_half_records(spec.test.record_interval_mm);
    window = std::make_unique<WindowRecorder>(o);
  }
  std::optional<DirectShearResult> run;
  try {
    run = run_direct_shear(setup, control, window.get(), cache);
  } catch (const NumericalInstability& e) {
    throw JobFailed(instability_problem(e));
  } catch (const StageLimitExceeded& e) {
    throw JobFailed(
        problem(500, "/problems/stage-limit", "A stage of the test did not finish", e.what()));
  } catch (const PreparationOutOfReach& e) {
    throw JobFailed(out_of_reach_problem(spec, e));
  } catch (const InvalidSetup& e) {
    throw JobFailed(
        problem(500, "/problems/invalid-setup", "The engine rejected the setup", e.what()));
  }
  if (!run) return std::nullopt;
  if (control.on_progress) control.on_progress({Stage::analysing, 0.0, run->steps, 0.0});
  if (window) window->finish();
  const JobResult result = analyse(spec, *run, window.get(), setup.threads);
  JobOutput out;
  out.parameters = result.parameters;
  out.parameter_units = parameter_units();
  out.curves = curves_json(result.table);
  std::ostringstream csv;
  write_curves_csv(csv, result.table);
  out.curves_csv = csv.str();
  out.bands = result.bands_doc;
  out.fields = result.fields;
  out.columns = result.columns;
  out.fabric = result.fabric;
  if (control.on_progress) control.on_progress({Stage::analysing, 1.0, run->steps, 0.0});
  return out;
}

json result_document(const JobSpec& spec, const JobOutput& o) {
  return {
      {"spec", to_json(spec)}, {"parameters", o.parameters}, {"parameter_units", o.parameter_units},
      {"curves", o.curves},    {"bands", o.bands},           {"fields", o.fields},
      {"columns", o.columns},  {"fabric", o.fabric}};
}

}  // namespace shearbox
