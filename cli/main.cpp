// shearbox: one executable, subcommands: `run` (a direct shear test from the command line),
// `series` (a test series and its envelope), `export` (AGS4) and `serve` (the HTTP service).
#include <cstdio>
#include <cstring>
#include <string_view>

#include "export_command.hpp"
#include "run_command.hpp"
#include "series_command.hpp"
#include "serve_command.hpp"

namespace {

constexpr const char* kUsage =
    "shearbox " SHEARBOX_VERSION
    " - 2D DEM simulation of the direct shear test (Wang, Dove & Gutierrez 2007)\n"
    "\n"
    "usage: shearbox <command> [options]\n"
    "\n"
    "commands:\n"
    "  run         run one direct shear test (shearbox run --help)\n"
    "  series      run a test series and fit its failure envelope (shearbox series --help)\n"
    "  export      write a job's or a series' results as AGS4 (shearbox export --help)\n"
    "  serve       run the HTTP service (shearbox serve --help)\n"
    "  version     print the version\n"
    "  help        print this text\n";

}  // namespace

int main(int argc, char** argv) {
  const std::string_view cmd = argc > 1 ? argv[1] : "help";
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (cmd == "run") return shearbox::run_command(argc - 1, argv + 1);
  if (cmd == "series") return shearbox::series_command(argc - 1, argv + 1);
  if (cmd == "export") return shearbox::export_command(argc - 1, argv + 1);
  if (cmd == "serve") return shearbox::serve_command(argc - 1, argv + 1);
  if (cmd == "version" || cmd == "--version") {
    std::puts("shearbox " SHEARBOX_VERSION);
    return 0;
  }
  std::fprintf(stderr, "shearbox: unknown command '%s'\n\n%s", argv[1], kUsage);
  return 2;
}
