#include "export_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "api/ags4.hpp"
#include "api/problem.hpp"
#include "api/series_spec.hpp"
#include "cli_common.hpp"

namespace shearbox {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kExportUsage =
    "usage: shearbox export [--format ags4] [--out FILE] DIR\n"
    "\n"
    "Writes the results in DIR as an AGS4 file (to FILE, default standard output): DIR is a\n"
    "job's folder (result.json, from `shearbox run --out DIR`) or a series' folder\n"
    "(envelope.json and one folder per stress, from `shearbox series --out DIR`). The file\n"
    "holds PROJ, TRAN, LOCA, SAMP, SHBG (c' and phi' of the series' envelope), SHBT (one row\n"
    "per specimen), ABBR, TYPE and UNIT. Exit status: 0 done, 2 usage, 1 unreadable folder.\n";

json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return json::parse(in);
}

// One specimen from a job folder's result.json.
Ags4Specimen specimen_of(const json& result) {
  const json& p = result.at("parameters");
  Ags4Specimen s{{std::nullopt, result.at("spec").at("test").at("normal_stress_kPa"), p}, {}};
  if (p.contains("critical_from_mm") && p["critical_from_mm"].is_number())
    s.critical_vertical_displacement_mm =
        vertical_displacement_at(result.value("curves", json()), p["critical_from_mm"]);
  return s;
}

std::string today() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[16];
  std::strftime(text, sizeof text, "%Y-%m-%d", &tm);
  return text;
}

Ags4Export read_folder(const fs::path& dir) {
  Ags4Export d;
  d.sample_id = fs::absolute(dir).lexically_normal().filename().string();
  if (d.sample_id.empty()) d.sample_id = "shearbox";
  d.date = today();
  d.producer = "shearbox " SHEARBOX_VERSION;
  if (fs::exists(dir / "envelope.json")) {
    const json doc = read_json(dir / "envelope.json");
    const json& series = doc.at("series");
    d.label = series.value("label", "");
    d.particle_density_kg_m3 = series.at("material").at("density_kg_m3");
    d.envelope = doc.at("envelope");
    for (const json& s : series.at("normal_stresses_kPa"))
      d.specimens.push_back(
          specimen_of(read_json(dir / stress_folder_name(s.get<double>()) / "result.json")));
    return d;
  }
  const json result = read_json(dir / "result.json");
  d.label = result.at("spec").value("label", "");
  d.particle_density_kg_m3 = result.at("spec").at("material").at("density_kg_m3");
  d.specimens.push_back(specimen_of(result));
  return d;
}

}  // namespace

int export_command(int argc, char** argv) {
  std::string out_file, dir;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(kExportUsage, stdout);
      return 0;
    } else if (a == "--format") {
      if (k + 1 >= argc || std::string(argv[++k]) != "ags4")
        return usage_problem("--format takes ags4 (the only format this command writes)",
                             kExportUsage);
    } else if (a == "--out") {
      if (k + 1 >= argc) return usage_problem("--out needs a value", kExportUsage);
      out_file = argv[++k];
    } else if (!a.empty() && a[0] == '-') {
      return usage_problem("unknown option '" + a + "'", kExportUsage);
    } else if (dir.empty()) {
      dir = a;
    } else {
      return usage_problem("give one folder, got '" + dir + "' and '" + a + "'", kExportUsage);
    }
  }
  if (dir.empty()) return usage_problem("name the folder to export", kExportUsage);
  std::string text;
  try {
    text = write_ags4(read_folder(dir));
  } catch (const std::exception& e) {
    return print_problem(
        1, problem(500, "/problems/unreadable-results", "The folder holds no readable results",
                   std::string(e.what()) + " (in " + dir + ")"));
  }
  if (out_file.empty()) {
    std::cout << text;
    return 0;
  }
  std::ofstream out(out_file, std::ios::binary);
  out << text;
  if (!out)
    return print_problem(
        1, problem(500, "/problems/io", "Cannot write the file", "writing " + out_file));
  return 0;
}

}  // namespace shearbox
