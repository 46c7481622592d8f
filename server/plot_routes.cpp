// The plot routes: a job's plots as SVG drawn from its stored result sections (plots/), listed at
// /v1/jobs/{id}/plots. Results never change once stored, so a plot is drawn on request and the
// client may keep it.
#include <httplib.h>

#include "plots/envelope_plot.hpp"
#include "plots/job_plots.hpp"
#include "server/documents.hpp"
#include "server/route_helpers.hpp"
#include "server/series_document.hpp"
#include "server/service.hpp"
#include "server/text.hpp"

namespace shearbox::server {

using json = nlohmann::json;
using httplib::Request;
using httplib::Response;
using Params = std::vector<std::string>;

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

}  // namespace

void Service::build_plot_routes() {
  Store& store = *store_;
  routes_.push_back(
      {"GET",
       "/v1/jobs/{id}/plots",
       "listPlots",
       "The job's plots (SVG): name, title and link of each; switched-off analyses have none",
       {},
       {200, 404, 409},
       false,
       [&store, this](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         const std::optional<JobRow> row = succeeded_job(res, id);
         if (!row) return;
         json list = json::array();
         const plots::JobDocuments docs =
             job_documents(store, *row, {"curves", "fields", "columns", "fabric"});
         for (const plots::PlotInfo& info : plots::list_plots(docs))
           list.push_back({{"name", info.name},
                           {"title", info.title},
                           {"link", "/v1/jobs/" + id + "/plots/" + info.name + ".svg"}});
         send_json(res, 200, {{"job_id", id}, {"plots", list}});
       }});

  Route plot{"GET",
             "/v1/jobs/{id}/plots/{name}.svg",
             "getPlot",
             "One plot as SVG (names as listed by /v1/jobs/{id}/plots)",
             {},
             {200, 404, 409},
             false,
             [&store, this](const Request&, Response& res, const Params& p) {
               const std::string& id = p.at(0);
               const std::optional<JobRow> row = succeeded_job(res, id);
               if (!row) return;
               const std::optional<std::string> svg = plots::draw_plot(
                   job_documents(store, *row, plots::sections_of_plot(p.at(1))), p.at(1));
               if (!svg)
                 return send_problem(res, 404, "/problems/no-plot", "No such plot",
                                     "job " + id + " has no plot '" + p.at(1) +
                                         "' (its analysis was switched off, or the name is not one "
                                         "of GET /v1/jobs/" +
                                         id + "/plots)");
               send_svg(res, *svg);
             }};
  plot.content_type = "image/svg+xml";
  routes_.push_back(std::move(plot));
  build_series_plot_routes();
}

// A series' plots: the failure envelope, drawn from the stored envelope document only.
void Service::build_series_plot_routes() {
  Store& store = *store_;
  routes_.push_back(
      {"GET",
       "/v1/series/{id}/plots",
       "listSeriesPlots",
       "The series' plots (SVG): the failure envelope once it was fitted; an empty list before",
       {},
       {200, 404},
       false,
       [&store](const Request&, Response& res, const Params& p) {
         const std::string& id = p.at(0);
         const std::optional<SeriesRow> s = is_job_id(id) ? store.get_series(id) : std::nullopt;
         if (!s) return series_not_found(res, id);
         json list = json::array();
         for (const plots::PlotInfo& info : plots::list_series_plots(fitted_envelope(*s)))
           list.push_back({{"name", info.name},
                           {"title", info.title},
                           {"link", "/v1/series/" + id + "/plots/" + info.name + ".svg"}});
         send_json(res, 200, {{"series_id", id}, {"plots", list}});
       }});

  Route plot{"GET",
             "/v1/series/{id}/plots/{name}.svg",
             "getSeriesPlot",
             "One series plot as SVG: envelope.svg, tau against sigma_n with the points and the "
             "fitted lines; 404 until the envelope exists",
             {},
             {200, 404},
             false,
             [&store](const Request&, Response& res, const Params& p) {
               const std::string& id = p.at(0);
               const std::optional<SeriesRow> s =
                   is_job_id(id) ? store.get_series(id) : std::nullopt;
               if (!s) return series_not_found(res, id);
               const std::optional<std::string> svg =
                   p.at(1) == "envelope" ? plots::draw_envelope(fitted_envelope(*s)) : std::nullopt;
               if (!svg)
                 return send_problem(res, 404, "/problems/no-plot", "No such plot",
                                     "series " + id + " has no plot '" + p.at(1) +
                                         "' (the envelope plot exists once every job has "
                                         "succeeded and the envelope was fitted; GET /v1/series/" +
                                         id + "/plots lists what there is)");
               send_svg(res, *svg);
             }};
  plot.content_type = "image/svg+xml";
  routes_.push_back(std::move(plot));
}

}  // namespace shearbox::server
