// The pages under / (docs/SERVICE.md, "Pages"): one HTML shell for the history (/), a job
// (/jobs/{id}), the submit form (/submit) and the series (/series, /series/{id}), and its script
// and style sheet. The shell and the assets are static and hold no data, so they are served without
// the token; the script renders each page from the API, sending the token as a bearer header.
#include <httplib.h>

#include "server/documents.hpp"
#include "server/pages.hpp"
#include "server/route_helpers.hpp"

namespace shearbox::server {

namespace {

const PageAsset* find_asset(std::string_view name) {
  for (const PageAsset& a : page_assets())
    if (a.name == name) return &a;
  return nullptr;
}

// The same bytes for the life of the binary: an ETag lets a browser revalidate with a 304. The
// status is left to httplib, which answers a Range request for an asset with 206.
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

// Every page is the one shell; its script renders the page from the API.
void get_page(const RouteContext&, const Request& req, Response& res, const Params&) {
  send_asset(req, res, *find_asset("shell.html"));
}

void get_page_asset(const RouteContext&, const Request& req, Response& res, const Params& p) {
  const PageAsset* a = find_asset(p.at(0));
  if (!a || a->name == "shell.html")
    return send_problem(res, 404, "/problems/not-found", "Not found",
                        "no page asset '" + p.at(0) + "'");
  send_asset(req, res, *a);
}

Route page(const RouteContext& c, const char* path, const char* operation_id, const char* summary) {
  return {.method = "GET",
          .path = path,
          .operation_id = operation_id,
          .summary = summary,
          .responses = {200, 304},
          .handler = bind_handler(c, get_page),
          .content_type = "text/html",
          .open = true};
}

}  // namespace

std::vector<Route> page_routes(const RouteContext& c) {
  return {
      page(c, "/", "pageHistory", "Page: the job history with filters (HTML)"),
      page(c, "/submit", "pageSubmit", "Page: the form to submit a job (HTML)"),
      page(c, "/jobs/{id}", "pageJob",
           "Page: one job, its progress, parameters, plots and downloads (HTML)"),
      page(c, "/series", "pageSeriesList", "Page: the test series, newest first (HTML)"),
      page(c, "/series/{id}", "pageSeries",
           "Page: one series, its jobs' progress, the envelope and its plot (HTML)"),
      {.method = "GET",
       .path = "/pages/{file}",
       .operation_id = "getPageAsset",
       .summary = "The pages' script and style sheet",
       .responses = {200, 304, 404},
       .handler = bind_handler(c, get_page_asset),
       .content_type = "text/javascript",
       .open = true},
  };
}

}  // namespace shearbox::server
