// The window's peak stress ratio against the window height (paper Fig. 6b), from one run: one
// WindowRecorder per height rides along the same engine run. Also writes the run's full result
// (at the spec's own window height) like `shearbox run`, so one run gives the issue-4
// acceptance figures. Usage:
//   window_height [--preset D] [--set path=value ...] [--heights 7,14,28,42] [--out DIR]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/window_peak.hpp"
#include "api/job_runner.hpp"
#include "api/result_json.hpp"

using namespace shearbox;
using json = nlohmann::json;

int main(int argc, char** argv) {
  json request = {{"preset", "D"}};
  std::vector<double> heights = {7, 14, 28, 42, 56};
  std::string out = "window-height";
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string a = argv[k], v = argv[k + 1];
    if (a == "--preset") {
      request["preset"] = v;
    } else if (a == "--set") {
      const auto eq = v.find('=');
      std::string ptr(1, '/');
      ptr.append(v, 0, eq);  // (not "/" + substr: GCC 12's -Wrestrict false positive)
      for (char& c : ptr)
        if (c == '.') c = '/';
      try {
        request[json::json_pointer(ptr)] = json::parse(v.substr(eq + 1));
      } catch (const json::parse_error&) {
        request[json::json_pointer(ptr)] = v.substr(eq + 1);
      }
    } else if (a == "--heights") {
      heights.clear();
      std::stringstream ss(v);
      for (std::string h; std::getline(ss, h, ',');) heights.push_back(std::stod(h));
    } else if (a == "--out") {
      out = v;
    }
  }
  const JobSpec spec = parse_job_spec(request);
  const DirectShearSetup setup = to_setup(spec);
  auto options = [&](double height_mm) {
    WindowOptions o;
    o.box_length = setup.box_length;
    o.window_height = height_mm * 1e-3;
    o.thickness = setup.thickness;
    o.grid_dx = spec.analysis.grid_dx_mm * 1e-3;
    o.grid_dy = spec.analysis.grid_dy_mm * 1e-3;
    o.increment_half_records = increment_half_records(spec.test.record_interval_mm);
    return o;
  };
  WindowRecorder main_window(options(spec.analysis.window_height_mm));
  std::vector<std::unique_ptr<WindowRecorder>> extra;
  ObserverFan fan;
  fan.add(&main_window);
  for (double h : heights) {
    WindowOptions o = options(h);
    o.anisotropy = false;
    extra.push_back(std::make_unique<WindowRecorder>(o));
    fan.add(extra.back().get());
  }
  RunControl control;
  control.on_progress = [](const Progress& p) {
    static int last = -1;
    const int pc = static_cast<int>(p.fraction * 10);
    if (pc == last) return;
    const std::string_view name = stage_name(p.stage);
    std::fprintf(stderr, "%.*s %d0%%\n", int(name.size()), name.data(), pc);
    last = pc;
  };
  const auto run = run_direct_shear(setup, control, &fan);
  main_window.finish();
  for (auto& e : extra) e->finish();
  const JobResult r = analyse(spec, *run, &main_window);
  std::filesystem::create_directories(out);
  JobOutput o;
  o.parameters = r.parameters;
  o.parameter_units = parameter_units();
  o.curves = curves_json(r.table);
  o.bands = r.bands_doc;
  o.fields = r.fields;
  o.columns = r.columns;
  std::ofstream(out + "/result.json") << result_document(spec, o).dump(1) << "\n";
  std::ofstream csv(out + "/curves.csv");
  write_curves_csv(csv, r.table);

  std::printf("boundary: peak ratio %.3f (phi_ds %.1f deg) at %.2f mm\n",
              r.boundary.peak_stress_ratio, r.boundary.peak_phi_ds_deg,
              r.boundary.peak_displacement_mm);
  std::printf("height_mm  peak_ratio_ds  phi_ds_deg  at_mm  peak_ratio_ps  phi_ps_deg  at_mm\n");
  for (std::size_t k = 0; k < heights.size(); ++k) {
    const auto& w = extra[k]->records();
    const std::size_t ids = window_peak_ds_record(w), ips = window_peak_record(w);
    std::printf("%9.1f  %13.3f  %10.1f  %5.2f  %13.3f  %10.1f  %5.2f\n", heights[k],
                w[ids].stress.ratio_ds, deg(w[ids].stress.phi_ds), w[ids].displacement * 1e3,
                w[ips].stress.ratio_ps, deg(w[ips].stress.phi_ps), w[ips].displacement * 1e3);
  }
  return 0;
}
