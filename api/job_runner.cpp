#include "job_runner.hpp"

#include <sstream>

#include "api/result_json.hpp"
#include "engine/direct_shear.hpp"
#include "engine/errors.hpp"

namespace shearbox {

using json = nlohmann::json;

JobFailed::JobFailed(json problem)
    : std::runtime_error(problem.value("detail", std::string("the run failed"))),
      problem_(std::move(problem)) {}

std::optional<JobOutput> run_job(const JobSpec& spec, const RunControl& control,
                                 int threads_override) {
  DirectShearSetup setup = to_setup(spec);
  if (threads_override > 0) setup.threads = threads_override;
  std::optional<DirectShearResult> run;
  try {
    run = run_direct_shear(setup, control);
  } catch (const NumericalInstability& e) {
    throw JobFailed({{"type", "/problems/numerical-instability"},
                     {"title", "The simulation became numerically unstable"},
                     {"status", 500},
                     {"detail", e.what()},
                     {"quantity", e.quantity()},
                     {"value", e.value()},
                     {"limit", e.limit()},
                     {"step", e.step()}});
  } catch (const StageLimitExceeded& e) {
    throw JobFailed({{"type", "/problems/stage-limit"},
                     {"title", "A stage of the test did not finish"},
                     {"status", 500},
                     {"detail", e.what()}});
  } catch (const InvalidSetup& e) {
    throw JobFailed({{"type", "/problems/invalid-setup"},
                     {"title", "The engine rejected the setup"},
                     {"status", 500},
                     {"detail", e.what()}});
  }
  if (!run) return std::nullopt;
  if (control.on_progress) control.on_progress({"analysing", 0.0, run->steps, 0.0});
  const JobResult result = analyse(spec, *run);
  JobOutput out;
  out.parameters = result.parameters;
  out.parameter_units = parameter_units();
  out.curves = curves_json(result.curves);
  std::ostringstream csv;
  write_curves_csv(csv, result.curves);
  out.curves_csv = csv.str();
  out.bands = result.bands;
  out.fields = result.fields;
  out.columns = result.columns;
  if (control.on_progress) control.on_progress({"analysing", 1.0, run->steps, 0.0});
  return out;
}

json result_document(const JobSpec& spec, const JobOutput& o) {
  return {
      {"spec", to_json(spec)}, {"parameters", o.parameters}, {"parameter_units", o.parameter_units},
      {"curves", o.curves},    {"bands", o.bands},           {"fields", o.fields},
      {"columns", o.columns}};
}

}  // namespace shearbox
