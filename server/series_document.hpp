// The series status document (GET /v1/series/{id}) and its history form, from the series row,
// its jobs' rows and their in-memory progress.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/job_manager.hpp"
#include "server/store.hpp"

namespace shearbox::server {

// The series, its jobs (each as its history item with normal_stress_kPa), the progress over
// them, the failed job's error, the envelope once all have succeeded and links. `live` is
// JobManager::live_all() (read before the rows). `with_request` false gives the history item.
nlohmann::json series_document(const SeriesRow& series, const std::vector<JobRow>& jobs,
                               const std::map<std::string, LiveJob>& live,
                               bool with_request = true);

// The series' fitted envelope document; null until every job succeeded, and when the fit failed
// (the stored document then holds only an error).
nlohmann::json fitted_envelope(const SeriesRow& series);

// The applied normal stress of a stored job (its request's test.normal_stress_kPa).
double normal_stress_of(const JobRow& job);

}  // namespace shearbox::server
