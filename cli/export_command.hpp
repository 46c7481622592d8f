// `shearbox export`: the AGS4 file of a job folder (`shearbox run --out`) or a series folder
// (`shearbox series --out`), the same file the service serves at /export?format=ags4.
#pragma once

namespace shearbox {
int export_command(int argc, char** argv);  // argv[0] is "export"
}
