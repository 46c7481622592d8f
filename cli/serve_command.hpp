// `shearbox serve`: the HTTP service (docs/SERVICE.md) until SIGTERM/SIGINT.
#pragma once

namespace shearbox {
int serve_command(int argc, char** argv);  // argv[0] is "serve"
}
