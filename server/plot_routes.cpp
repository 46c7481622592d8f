// The plot routes: a job's plots as SVG drawn from its stored result sections (plots/), listed at
// /v1/jobs/{id}/plots. Results never change once stored, so a plot is drawn on request and the
// client may keep it.
#include <httplib.h>

#include "plots/job_plots.hpp"
#include "server/documents.hpp"
#include "server/service.hpp"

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

  Route plot{
      "GET",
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
        const std::optional<std::string> svg =
            plots::draw_plot(job_documents(store, *row, plots::sections_of_plot(p.at(1))), p.at(1));
        if (!svg)
          return send_problem(res, 404, "/problems/no-plot", "No such plot",
                              "job " + id + " has no plot '" + p.at(1) +
                                  "' (its analysis was switched off, or the name is not one "
                                  "of GET /v1/jobs/" +
                                  id + "/plots)");
        res.set_header("Cache-Control", "private, max-age=3600");
        // Opened on its own an SVG is a document: it may not run scripts or load anything.
        res.set_header("Content-Security-Policy", "default-src 'none'; style-src 'unsafe-inline'");
        res.set_header("X-Content-Type-Options", "nosniff");
        res.set_content(*svg, "image/svg+xml; charset=utf-8");
      }};
  plot.content_type = "image/svg+xml";
  routes_.push_back(std::move(plot));
}

}  // namespace shearbox::server
