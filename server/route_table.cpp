#include "server/route_table.hpp"

namespace shearbox::server {

std::vector<Route> route_table(const RouteContext& c) {
  std::vector<Route> table;
  for (auto* part : {job_routes, result_routes, service_routes, series_routes, export_routes,
                     plot_routes, page_routes}) {
    std::vector<Route> rows = part(c);
    table.insert(table.end(), std::make_move_iterator(rows.begin()),
                 std::make_move_iterator(rows.end()));
  }
  return table;
}

}  // namespace shearbox::server
