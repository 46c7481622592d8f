#pragma once

namespace shearbox {
int series_command(int argc, char** argv);
}
