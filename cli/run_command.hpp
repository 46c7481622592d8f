// `shearbox run`: one direct shear test from the command line, same spec and results as the API.
#pragma once

namespace shearbox {
int run_command(int argc, char** argv);  // argv[0] is "run"
}
