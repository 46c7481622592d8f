// The failure envelope of a test series as a plot (issue 26): tau against sigma_n with each
// specimen's point (peak and critical state, each its own marker shape), the least-squares lines
// tau = c' + sigma_n tan(phi') and the lines through the origin, drawn from the stored envelope
// document (api/series_envelope.hpp) so the server and `shearbox series` draw the same figure.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plots/job_plots.hpp"

namespace shearbox::plots {

// The plots a series has: the envelope once it was fitted, else none.
std::vector<PlotInfo> list_series_plots(const nlohmann::json& envelope);

// The envelope plot; nothing when the document has no fitted peak envelope (not yet fitted, or
// fitted with an error). Both axes start at 0, so the intercept c' shows.
std::optional<std::string> draw_envelope(const nlohmann::json& envelope);

}  // namespace shearbox::plots
