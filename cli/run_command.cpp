#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/job_runner.hpp"
#include "api/job_spec.hpp"
#include "api/specimen_store.hpp"
#include "cli_common.hpp"
#include "plots/job_plots.hpp"

namespace shearbox {

namespace {

using json = nlohmann::json;

constexpr const char* kRunUsage =
    "usage: shearbox run [--preset A..K] [--spec FILE.json] [--set path=value ...] [--out DIR]\n"
    "                    [--specimen-cache DIR] [--plots none|boundary|all]\n"
    "\n"
    "Runs one direct shear test and writes DIR/result.json (normalised spec, parameters, curves),\n"
    "DIR/curves.csv and the plots as SVG in DIR/plots/ (--plots: all, the default; boundary, the\n"
    "curve plots only; none). --set takes a field path of the job spec, e.g.\n"
    "  --set test.normal_stress_kPa=300 --set specimen.box_length_mm=22\n"
    "--specimen-cache DIR keeps consolidated specimens there and reuses them: a series that\n"
    "changes only the shearing stage consolidates once (results identical either way).\n"
    "Default DIR: shearbox-result. Exit status: 0 done, 2 invalid spec, 1 run failed,\n"
    "130 interrupted (Ctrl-C cancels the run).\n";

// The critical phi_ds for the one-line summary; an end-of-test value says so, as the result does.
std::string critical_text(const json& p) {
  const json phi = p.value("critical_phi_ds_deg", json(nullptr));
  if (!phi.is_number()) return "not available";
  const bool end_of_test = p.value("critical_source", json(nullptr)) == "end_of_test";
  char text[64];
  std::snprintf(text, sizeof text, "%.1f deg%s", phi.get<double>(),
                end_of_test ? " (end of test)" : "");
  return text;
}

// DIR/plots/NAME.svg for each plot of the set (the server's GET /v1/jobs/{id}/plots/NAME.svg).
bool write_plots(const json& result, plots::PlotSet set, const std::string& dir) {
  const plots::JobDocuments docs = plots::documents_of_result(result);
  const std::vector<plots::PlotInfo> list = plots::list_plots(docs, set);
  if (list.empty()) return true;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const plots::PlotInfo& p : list) {
    std::ofstream out(dir + "/" + p.name + ".svg");
    out << plots::draw_plot(docs, p.name).value_or("");
    if (!out) return false;
  }
  return true;
}

class ProgressBar {
 public:
  ProgressBar() : tty_(isatty(fileno(stderr)) != 0) {}
  void operator()(const Progress& p) {
    const int percent = static_cast<int>(p.fraction * 100.0);
    const std::string_view name = stage_name(p.stage);
    if (tty_) {
      const int filled = percent / 4;
      std::fprintf(stderr, "\r%-13.*s [%-25s] %3d%%", static_cast<int>(name.size()), name.data(),
                   std::string(static_cast<std::size_t>(filled), '#').c_str(), percent);
      std::fflush(stderr);
      if (p.fraction >= 1.0) std::fputc('\n', stderr);
      return;
    }
    // Plain lines: one per stage start and per tenth of the stage.
    const int decile = percent / 10;
    if (stage_ != p.stage || decile != decile_) {
      std::fprintf(stderr, "%.*s %d%%\n", static_cast<int>(name.size()), name.data(), decile * 10);
      stage_ = p.stage;
      decile_ = decile;
    }
  }

 private:
  bool tty_;
  std::optional<Stage> stage_;
  int decile_ = -1;
};

}  // namespace

int run_command(int argc, char** argv) {
  std::string out_dir = "shearbox-result";
  SpecOptions options;
  std::string cache_dir;
  plots::PlotSet plot_set = plots::PlotSet::all;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++k];
    };
    try {
      if (a == "--help" || a == "-h") {
        std::fputs(kRunUsage, stdout);
        return 0;
      } else if (options.take(a, value)) {
      } else if (a == "--out") {
        out_dir = value();
      } else if (a == "--specimen-cache") {
        cache_dir = value();
      } else if (a == "--plots") {
        const std::string name = value();
        const std::optional<plots::PlotSet> set = plots::plot_set_named(name);
        if (!set)
          return usage_problem("--plots takes none, boundary or all, got '" + name + "'",
                               kRunUsage);
        plot_set = *set;
      } else {
        return usage_problem("unknown option '" + a + "'", kRunUsage);
      }
    } catch (const std::invalid_argument& e) {
      return usage_problem(e.what(), kRunUsage);
    }
  }
  JobSpec spec;
  try {
    spec = parse_job_spec(build_request(options));
  } catch (const std::invalid_argument& e) {
    return usage_problem(e.what(), kRunUsage);
  } catch (const SpecError& e) {
    return spec_problem(e);
  }

  std::unique_ptr<DirectorySpecimenCache> cache;
  if (!cache_dir.empty()) {
    try {
      cache = std::make_unique<DirectorySpecimenCache>(cache_dir, 64);
    } catch (const std::filesystem::filesystem_error& e) {
      return usage_problem(std::string("--specimen-cache: ") + e.what(), kRunUsage);
    }
  }
  cancel_on_sigint();
  ProgressBar bar;
  RunControl control;
  control.cancel = &interrupt_flag();
  control.max_particle_steps = JobLimits{}.run_budget();  // the limits parse_job_spec checked
  control.on_progress = [&](const Progress& p) { bar(p); };
  std::optional<JobOutput> output;
  try {
    output = run_job(spec, control, 0, cache.get());
  } catch (const JobFailed& e) {
    return print_problem(1, e.problem());
  }
  if (!output) {
    std::fputs("\ncancelled\n", stderr);
    return 130;
  }
  if (!write_job_files(out_dir, spec, *output))
    return io_problem(out_dir + "/result.json and curves.csv");
  if (!write_plots(result_document(spec, *output), plot_set, out_dir + "/plots"))
    return io_problem("the plots in " + out_dir + "/plots/");
  const json& p = output->parameters;
  std::printf(
      "peak phi_ds %.1f deg at %.2f mm, critical phi_ds %s, peak psi %.1f deg; "
      "%zu particles, porosity %.3f%s; %.0f s\nresults in %s/\n",
      p["peak_phi_ds_deg"].get<double>(), p["peak_displacement_mm"].get<double>(),
      critical_text(p).c_str(), p["peak_psi_deg"].get<double>(),
      p["particle_count"].get<std::size_t>(), p["porosity"].get<double>(),
      p["specimen_from_cache"].get<bool>() ? " (specimen from the cache)" : "",
      p["wall_time_s"].get<double>(), out_dir.c_str());
  return 0;
}

}  // namespace shearbox
