// MODEL.md §9: one name per parameter, its unit the name's suffix; the list is what the
// parameters, their units and the job summary are read from.
#include <doctest/doctest.h>

#include <set>
#include <string>
#include <string_view>

#include "api/parameter_list.hpp"
#include "api/result_json.hpp"

using namespace shearbox;

namespace {
bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

// The unit MODEL.md §9 reads off a name's suffix; "" for none.
std::string unit_of_suffix(std::string_view name) {
  if (ends_with(name, "_mm_per_min")) return "mm/min";
  if (ends_with(name, "_per_mm")) return "1/mm";
  if (ends_with(name, "_per_s")) return "1/s";
  if (ends_with(name, "_deg")) return "deg";
  if (ends_with(name, "_mm")) return "mm";
  if (ends_with(name, "_kPa")) return "kPa";
  if (ends_with(name, "_a_s")) return "";  // the paper's shear-force anisotropy a_s (§7.4)
  if (ends_with(name, "_s")) return "s";
  if (name == "relative_density") return "%";  // the request's own field name and unit
  return "";
}
}  // namespace

TEST_CASE("each parameter is listed once, with the unit its name's suffix says") {
  std::set<std::string> names;
  for (const ParameterInfo& p : parameter_list()) {
    const std::string name = p.name;
    CAPTURE(name);
    CHECK(names.insert(p.name).second);
    CHECK(std::string(p.unit) == unit_of_suffix(p.name));
    CHECK(static_cast<bool>(p.value));
  }
  // parameter_units() is the list's name -> unit.
  CHECK(parameter_units().size() == names.size());
  for (const ParameterInfo& p : parameter_list()) CHECK(parameter_units()[p.name] == p.unit);
}

TEST_CASE("the job summary holds parameters every succeeded job has") {
  std::set<std::string> summary;
  for (const ParameterInfo& p : parameter_list())
    if (p.shown == ParameterShown::summary) {
      const std::string name = p.name;
      CAPTURE(name);
      CHECK(p.source == ParameterSource::run);  // not switched off with an analysis
      summary.insert(p.name);
    }
  // The jobs page's column (server/pages/app.js) and the pair docs/SERVICE.md names.
  for (const char* name : {"peak_phi_ds_deg", "critical_phi_ds_deg", "critical_source"})
    CHECK(summary.count(name) == 1);
}
