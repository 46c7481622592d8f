// What the subcommands that run jobs share: the spec options (--preset, --spec, --set) that
// build a request as `shearbox run` documents them, RFC 9457 problems on stderr with an exit
// code, and the files a finished job leaves in its folder.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/job_runner.hpp"
#include "api/job_spec.hpp"

namespace shearbox {

// Prints the problem document on stderr and returns `exit_code`.
int print_problem(int exit_code, const nlohmann::json& doc);
// A usage problem (exit code 2): the detail, then the command's usage text.
int usage_problem(const std::string& detail, const char* usage);
// The problem of results that cannot be written (exit code 1); `what` names the file or folder.
int io_problem(const std::string& what);
// The problem of a refused spec (422, each error a JSON pointer), exit code 2.
int spec_problem(const SpecError& e, const std::string& what = "job spec");

// Ctrl-C cancels: the flag running jobs poll (RunControl::cancel), set by SIGINT once
// cancel_on_sigint() has installed the handler.
std::atomic<bool>& interrupt_flag();
void cancel_on_sigint();

struct SpecOptions {
  std::string preset, spec_file;
  std::vector<std::pair<std::string, std::string>> sets;  // --set path=value, in order

  // Takes `arg` (and its value through next()) if it is one of the spec options; throws
  // std::invalid_argument with a usage message for a malformed one.
  template <class Next>
  bool take(const std::string& arg, Next next) {
    if (arg == "--preset") return (preset = next()), true;
    if (arg == "--spec") return (spec_file = next()), true;
    if (arg == "--set") return add_set(next()), true;
    return false;
  }
  void add_set(const std::string& path_value);
};

// The request the options describe: the --spec file, then --preset, then each --set (a path
// with dots, a JSON value or a bare word as a string). Throws std::invalid_argument naming the
// option when the file cannot be read or a value does not fit.
nlohmann::json build_request(const SpecOptions& options);

// DIR/result.json and DIR/curves.csv of one job (the folder is made). Returns false when a
// file cannot be written.
bool write_job_files(const std::string& dir, const JobSpec& spec, const JobOutput& output);

}  // namespace shearbox
