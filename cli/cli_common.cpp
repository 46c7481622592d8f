#include "cli_common.hpp"

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "api/problem.hpp"

namespace shearbox {

using json = nlohmann::json;

int print_problem(int exit_code, const json& doc) {
  std::cerr << doc.dump(2) << "\n";
  return exit_code;
}

int usage_problem(const std::string& detail, const char* usage) {
  return print_problem(
      2, problem(400, "/problems/usage", "Invalid command line", detail + "\n" + usage));
}

int io_problem(const std::string& what) {
  return print_problem(1, problem(500, "/problems/io", "Cannot write results", "writing " + what));
}

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }
}  // namespace

std::atomic<bool>& interrupt_flag() { return g_interrupted; }
void cancel_on_sigint() { std::signal(SIGINT, on_sigint); }

int spec_problem(const SpecError& e, const std::string& what) {
  return print_problem(2, invalid_spec_problem(e, what, "nothing was run"));
}

void SpecOptions::add_set(const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--set expects path=value, got '" + s + "'");
  sets.emplace_back(s.substr(0, eq), s.substr(eq + 1));
}

json build_request(const SpecOptions& o) {
  json request = json::object();
  if (!o.spec_file.empty()) {
    std::ifstream in(o.spec_file);
    if (!in) throw std::invalid_argument("cannot read --spec file '" + o.spec_file + "'");
    try {
      request = json::parse(in);
    } catch (const json::parse_error& e) {
      throw std::invalid_argument("--spec file '" + o.spec_file +
                                  "' is not valid JSON: " + e.what());
    }
  }
  if (!o.preset.empty()) request["preset"] = o.preset;
  for (const auto& [path, text] : o.sets) {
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
      throw std::invalid_argument("--set " + path + ": " + e.what());
    }
  }
  return request;
}

bool write_job_files(const std::string& dir, const JobSpec& spec, const JobOutput& output) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::ofstream result(dir + "/result.json");
  result << result_document(spec, output).dump(2) << "\n";
  std::ofstream csv(dir + "/curves.csv");
  csv << output.curves_csv;
  return static_cast<bool>(result) && static_cast<bool>(csv);
}

}  // namespace shearbox
