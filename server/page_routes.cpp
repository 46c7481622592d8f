// The pages under / (docs/SERVICE.md, "Pages"): one HTML shell for the history (/), a job
// (/jobs/{id}), the submit form (/submit) and the series (/series, /series/{id}), and its script
// and style sheet. The shell and the assets are static and hold no data, so they are served without
// the token; the script renders each page from the API, sending the token as a bearer header.
#include <httplib.h>

#include "server/documents.hpp"
#include "server/pages.hpp"
#include "server/route_helpers.hpp"
#include "server/service.hpp"
#include "server/text.hpp"

namespace shearbox::server {

using httplib::Request;
using httplib::Response;
using Params = std::vector<std::string>;

namespace {

const PageAsset* find_asset(std::string_view name) {
  for (const PageAsset& a : page_assets())
    if (a.name == name) return &a;
  return nullptr;
}

// The same bytes for the life of the binary: an ETag lets a browser revalidate with a 304.
void send_asset(const Request& req, Response& res, const PageAsset& a) {
  const std::string etag = etag_of(std::string(a.body));
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  // Only this server's own script, style and data; no frames (the token is typed into a page).
  res.set_header("Content-Security-Policy",
                 "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; "
                 "connect-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'");
  if (req.get_header_value("If-None-Match") == etag) {
    res.status = 304;
    return;
  }
  res.set_content(std::string(a.body), std::string(a.content_type));
}

}  // namespace

void Service::build_page_routes() {
  auto shell = [](const Request& req, Response& res, const Params&) {
    send_asset(req, res, *find_asset("shell.html"));
  };
  auto page = [&shell](const char* path, const char* id, const char* summary) {
    Route r{"GET", path, id, summary, {}, {200, 304}, false, shell};
    r.content_type = "text/html";
    r.open = true;
    return r;
  };
  routes_.push_back(page("/", "pageHistory", "Page: the job history with filters (HTML)"));
  routes_.push_back(page("/submit", "pageSubmit", "Page: the form to submit a job (HTML)"));
  routes_.push_back(page("/jobs/{id}", "pageJob",
                         "Page: one job, its progress, parameters, plots and downloads (HTML)"));
  routes_.push_back(
      page("/series", "pageSeriesList", "Page: the test series, newest first (HTML)"));
  routes_.push_back(page("/series/{id}", "pageSeries",
                         "Page: one series, its jobs' progress, the envelope and its plot (HTML)"));
  Route asset{"GET",
              "/pages/{file}",
              "getPageAsset",
              "The pages' script and style sheet",
              {},
              {200, 304, 404},
              false,
              [](const Request& req, Response& res, const Params& p) {
                const PageAsset* a = find_asset(p.at(0));
                if (!a || a->name == "shell.html")
                  return send_problem(res, 404, "/problems/not-found", "Not found",
                                      "no page asset '" + p.at(0) + "'");
                send_asset(req, res, *a);
              }};
  asset.content_type = "text/javascript";
  asset.open = true;
  routes_.push_back(std::move(asset));
}

}  // namespace shearbox::server
