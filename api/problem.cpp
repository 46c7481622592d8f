#include "api/problem.hpp"

namespace shearbox {

using json = nlohmann::json;

json problem(int status, const std::string& type, const std::string& title,
             const std::string& detail) {
  return {{"type", type}, {"title", title}, {"status", status}, {"detail", detail}};
}

json invalid_spec_problem(const SpecError& e, const std::string& what, const std::string& detail) {
  json errors = json::array();
  for (const FieldError& f : e.errors())
    errors.push_back({{"pointer", f.pointer}, {"detail", f.message}});
  json doc = problem(422, "/problems/invalid-spec", "The " + what + " is invalid", detail);
  doc["errors"] = std::move(errors);
  return doc;
}

}  // namespace shearbox
