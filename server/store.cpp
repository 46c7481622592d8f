// What both stores share: choosing one from --db, and the series envelope written with the last
// job's results (store_rows.hpp).
#include "server/store.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/pg_store.hpp"
#include "server/postgres.hpp"
#include "server/sqlite_store.hpp"
#include "server/store_rows.hpp"

namespace shearbox::server {

using json = nlohmann::json;

std::unique_ptr<Store> open_store(const std::string& db, const StoreOptions& options) {
  if (is_postgresql_url(db)) return std::make_unique<PgStore>(db, options.connections);
  return std::make_unique<SqliteStore>(db, options.connections, options.busy_timeout_ms);
}

std::optional<std::string> detail::envelope_if_complete(const std::string& series_id,
                                                        const std::vector<SeriesJobResult>& jobs) {
  std::vector<SeriesMember> members;
  for (const SeriesJobResult& j : jobs) {
    if (j.status != "succeeded") return std::nullopt;  // not the last one yet
    const json request = json::parse(j.request_json);
    members.push_back({j.id, request.at("test").at("normal_stress_kPa").get<double>(),
                       json::parse(j.parameters_json.value_or("null"))});
  }
  std::sort(members.begin(), members.end(), [](const SeriesMember& a, const SeriesMember& b) {
    return a.normal_stress_kPa < b.normal_stress_kPa;
  });
  json envelope;
  try {
    envelope = envelope_document(members);
  } catch (const std::exception& e) {
    // Cannot happen for a series the API accepted (3+ distinct stresses, each job a peak); if
    // it does, the series says why instead of undoing the job's results.
    envelope = {{"error", e.what()}};
    spdlog::error("series series_id={} envelope_error=\"{}\"", series_id, e.what());
  }
  if (envelope.contains("peak"))
    spdlog::info(
        "series series_id={} transition=succeeded peak_phi_deg={:.2f} "
        "peak_cohesion_kPa={:.2f}",
        series_id, envelope["peak"]["phi_deg"].get<double>(),
        envelope["peak"]["cohesion_kPa"].get<double>());
  return envelope.dump();
}

}  // namespace shearbox::server
