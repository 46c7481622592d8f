// The plots of one job, drawn from its stored result documents (the same JSON the API serves and
// `shearbox run` writes), so the server and the command line draw the same plots from the same
// data. A plot exists only when the analysis behind it was computed: plots of switched-off
// analyses are absent from the list, not empty.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shearbox::plots {

// A job's documents; a section that was not computed is null.
struct JobDocuments {
  nlohmann::json spec;     // the normalised job spec (target normal stress), may be null
  nlohmann::json curves;   // {"columns": {name: [..]}, "units": {...}}
  nlohmann::json fields;   // strain-field snapshots
  nlohmann::json bands;    // the /bands document (band centre line per snapshot)
  nlohmann::json columns;  // marked-column snapshots
  nlohmann::json fabric;   // contact fabric at peak: bins and fits (the rose diagrams)
};

// The documents of a result.json (api/job_runner.hpp result_document): its keys are the sections.
JobDocuments documents_of_result(const nlohmann::json& result);

// Which plots `shearbox run --plots` writes: none, the curve plots of the boundary
// measurements (stress ratio, vertical displacement, normal stress, energy), or all.
enum class PlotSet { none, boundary, all };
std::optional<PlotSet> plot_set_named(const std::string& name);

struct PlotInfo {
  std::string name;   // the file or route name without ".svg", e.g. "field_e12_3"
  std::string title;  // what it shows, for lists and captions
};

// The result sections (the members above, by their stored names) that drawing plot `name` reads,
// so a server loads only those; empty for a name that is no plot.
std::vector<std::string> sections_of_plot(const std::string& name);

// The plots this job has, in reading order.
std::vector<PlotInfo> list_plots(const JobDocuments& docs, PlotSet set = PlotSet::all);
// One plot as an SVG document; nothing when the job has no plot of that name.
std::optional<std::string> draw_plot(const JobDocuments& docs, const std::string& name);

}  // namespace shearbox::plots
