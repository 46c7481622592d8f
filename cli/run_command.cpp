#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "api/job_runner.hpp"
#include "api/job_spec.hpp"
#include "api/specimen_store.hpp"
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

std::atomic<bool> g_cancel{false};
extern "C" void on_sigint(int) { g_cancel.store(true); }

// RFC 9457 problem details, printed on stderr.
int problem(int exit_code, const json& doc) {
  std::cerr << doc.dump(2) << "\n";
  return exit_code;
}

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

int usage_problem(const std::string& detail) {
  return problem(2, {{"type", "/problems/usage"},
                     {"title", "Invalid command line"},
                     {"status", 400},
                     {"detail", detail + "\n" + kRunUsage}});
}

int io_problem(const std::string& path) {
  return problem(1, {{"type", "/problems/io"},
                     {"title", "Cannot write results"},
                     {"status", 500},
                     {"detail", "writing " + path}});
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
    if (tty_) {
      const int filled = percent / 4;
      std::fprintf(stderr, "\r%-13.*s [%-25s] %3d%%", static_cast<int>(p.stage.size()),
                   p.stage.data(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   percent);
      std::fflush(stderr);
      if (p.fraction >= 1.0) std::fputc('\n', stderr);
      return;
    }
    // Plain lines: one per stage start and per tenth of the stage.
    const int decile = percent / 10;
    if (stage_ != p.stage || decile != decile_) {
      std::fprintf(stderr, "%.*s %d%%\n", static_cast<int>(p.stage.size()), p.stage.data(),
                   decile * 10);
      stage_ = std::string(p.stage);
      decile_ = decile;
    }
  }

 private:
  bool tty_;
  std::string stage_;
  int decile_ = -1;
};

}  // namespace

int run_command(int argc, char** argv) {
  json request = json::object();
  std::string out_dir = "shearbox-result";
  std::vector<std::pair<std::string, std::string>> sets;
  std::string preset, spec_file, cache_dir;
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
      } else if (a == "--preset") {
        preset = value();
      } else if (a == "--spec") {
        spec_file = value();
      } else if (a == "--out") {
        out_dir = value();
      } else if (a == "--specimen-cache") {
        cache_dir = value();
      } else if (a == "--plots") {
        const std::string name = value();
        const std::optional<plots::PlotSet> set = plots::plot_set_named(name);
        if (!set) return usage_problem("--plots takes none, boundary or all, got '" + name + "'");
        plot_set = *set;
      } else if (a == "--set") {
        const std::string s = value();
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0)
          return usage_problem("--set expects path=value, got '" + s + "'");
        sets.emplace_back(s.substr(0, eq), s.substr(eq + 1));
      } else {
        return usage_problem("unknown option '" + a + "'");
      }
    } catch (const std::invalid_argument& e) {
      return usage_problem(e.what());
    }
  }
  if (!spec_file.empty()) {
    std::ifstream in(spec_file);
    if (!in) return usage_problem("cannot read --spec file '" + spec_file + "'");
    try {
      request = json::parse(in);
    } catch (const json::parse_error& e) {
      return problem(2, {{"type", "/problems/malformed-json"},
                         {"title", "The spec file is not valid JSON"},
                         {"status", 400},
                         {"detail", e.what()}});
    }
  }
  if (!preset.empty()) request["preset"] = preset;
  for (const auto& [path, text] : sets) {
    std::string pointer = "/" + path;
    for (char& c : pointer)
      if (c == '.') c = '/';
    json v;
    try {
      v = json::parse(text);
    } catch (const json::parse_error&) {
      v = text;  // a bare word is a string
    }
    try {
      request[json::json_pointer(pointer)] = v;
    } catch (const json::exception& e) {
      return usage_problem("--set " + path + ": " + e.what());
    }
  }

  JobSpec spec;
  try {
    spec = parse_job_spec(request);
  } catch (const SpecError& e) {
    json errors = json::array();
    for (const FieldError& f : e.errors())
      errors.push_back({{"pointer", f.pointer}, {"detail", f.message}});
    return problem(2, {{"type", "/problems/invalid-spec"},
                       {"title", "The job spec is invalid"},
                       {"status", 422},
                       {"detail", "nothing was run"},
                       {"errors", errors}});
  }

  std::unique_ptr<DirectorySpecimenCache> cache;
  if (!cache_dir.empty()) {
    try {
      cache = std::make_unique<DirectorySpecimenCache>(cache_dir, 64);
    } catch (const std::filesystem::filesystem_error& e) {
      return usage_problem(std::string("--specimen-cache: ") + e.what());
    }
  }
  std::signal(SIGINT, on_sigint);
  ProgressBar bar;
  RunControl control;
  control.cancel = &g_cancel;
  control.max_particle_steps = JobLimits{}.run_budget();  // the limits parse_job_spec checked
  control.on_progress = [&](const Progress& p) { bar(p); };
  std::optional<JobOutput> output;
  try {
    output = run_job(spec, control, 0, cache.get());
  } catch (const JobFailed& e) {
    return problem(1, e.problem());
  }
  if (!output) {
    std::fputs("\ncancelled\n", stderr);
    return 130;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const json result = result_document(spec, *output);
  std::ofstream(out_dir + "/result.json") << result.dump(2) << "\n";
  std::ofstream csv(out_dir + "/curves.csv");
  csv << output->curves_csv;
  if (!csv) return io_problem(out_dir + "/curves.csv");
  if (!write_plots(result, plot_set, out_dir + "/plots")) return io_problem(out_dir + "/plots/");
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
