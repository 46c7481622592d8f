// The plot routes: a job's plots as SVG drawn from its stored result sections (plots/), listed at
// /v1/jobs/{id}/plots, and a series' envelope plot, listed at /v1/series/{id}/plots. Results never
// change once stored, so a plot is drawn on request and the client may keep it.
#include <httplib.h>

#include "plots/envelope_plot.hpp"
#include "plots/job_plots.hpp"
#include "server/documents.hpp"
#include "server/route_helpers.hpp"
#include "server/series_document.hpp"

namespace shearbox::server {

namespace {

// The documents the plots are drawn from: the stored sections named (a plot reads one or two:
// the fields of a full-size job are megabytes, not worth parsing for a curve), and the
// normalised spec (the target normal stress) from the job row.
plots::JobDocuments job_documents(Store& store, const JobRow& row,
                                  const std::vector<std::string>& sections) {
  plots::JobDocuments d;
  d.spec = json::parse(row.request_json, nullptr, false);
  for (const std::string& name : sections) {
    const std::optional<std::string> text = store.result(row.id, name);
    const json doc = text ? json::parse(*text, nullptr, false) : json(nullptr);
    if (name == "curves") d.curves = doc;
    if (name == "fields") d.fields = doc;
    if (name == "bands") d.bands = doc;
    if (name == "columns") d.columns = doc;
    if (name == "fabric") d.fabric = doc;
  }
  return d;
}

// The list of plots: name, title and the link of each under `base` ("/v1/jobs/{id}/plots").
json plot_list(const std::vector<plots::PlotInfo>& plots, const std::string& base) {
  json list = json::array();
  for (const plots::PlotInfo& info : plots)
    list.push_back(
        {{"name", info.name}, {"title", info.title}, {"link", base + "/" + info.name + ".svg"}});
  return list;
}

// The plot, or the 404 problem saying why there is none.
void send_plot(Response& res, const std::optional<std::string>& svg, const std::string& why_none) {
  if (!svg) return send_problem(res, 404, "/problems/no-plot", "No such plot", why_none);
  send_svg(res, *svg);
}

void list_job_plots(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<JobRow> row = succeeded_job(c.store, res, id);
  if (!row) return;
  const plots::JobDocuments docs =
      job_documents(c.store, *row, {"curves", "fields", "columns", "fabric"});
  send_json(
      res, 200,
      {{"job_id", id}, {"plots", plot_list(plots::list_plots(docs), "/v1/jobs/" + id + "/plots")}});
}

void get_job_plot(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<JobRow> row = succeeded_job(c.store, res, id);
  if (!row) return;
  const std::optional<std::string> svg =
      plots::draw_plot(job_documents(c.store, *row, plots::sections_of_plot(p.at(1))), p.at(1));
  send_plot(res, svg,
            "job " + id + " has no plot '" + p.at(1) +
                "' (its analysis was switched off, or the name is not one of GET /v1/jobs/" + id +
                "/plots)");
}

// A series' plots: the failure envelope, drawn from the stored envelope document only.
void list_plots_of_series(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<SeriesRow> s = find_series(c.store, res, id);
  if (!s) return;
  send_json(res, 200,
            {{"series_id", id},
             {"plots", plot_list(plots::list_series_plots(fitted_envelope(*s)),
                                 "/v1/series/" + id + "/plots")}});
}

void get_plot_of_series(const RouteContext& c, const Request&, Response& res, const Params& p) {
  const std::string& id = p.at(0);
  const std::optional<SeriesRow> s = find_series(c.store, res, id);
  if (!s) return;
  const std::optional<std::string> svg =
      p.at(1) == "envelope" ? plots::draw_envelope(fitted_envelope(*s)) : std::nullopt;
  send_plot(res, svg,
            "series " + id + " has no plot '" + p.at(1) +
                "' (the envelope plot exists once every job has succeeded and the envelope was "
                "fitted; GET /v1/series/" +
                id + "/plots lists what there is)");
}

}  // namespace

std::vector<Route> plot_routes(const RouteContext& c) {
  return {
      {.method = "GET",
       .path = "/v1/jobs/{id}/plots",
       .operation_id = "listPlots",
       .summary =
           "The job's plots (SVG): name, title and link of each; switched-off analyses have none",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, list_job_plots)},
      {.method = "GET",
       .path = "/v1/jobs/{id}/plots/{name}.svg",
       .operation_id = "getPlot",
       .summary = "One plot as SVG (names as listed by /v1/jobs/{id}/plots)",
       .responses = {200, 404, 409},
       .handler = bind_handler(c, get_job_plot),
       .content_type = "image/svg+xml"},
      {.method = "GET",
       .path = "/v1/series/{id}/plots",
       .operation_id = "listSeriesPlots",
       .summary =
           "The series' plots (SVG): the failure envelope once it was fitted; an empty list before",
       .responses = {200, 404},
       .handler = bind_handler(c, list_plots_of_series)},
      {.method = "GET",
       .path = "/v1/series/{id}/plots/{name}.svg",
       .operation_id = "getSeriesPlot",
       .summary = "One series plot as SVG: envelope.svg, tau against sigma_n with the points and "
                  "the fitted lines; 404 until the envelope exists",
       .responses = {200, 404},
       .handler = bind_handler(c, get_plot_of_series),
       .content_type = "image/svg+xml"},
  };
}

}  // namespace shearbox::server
