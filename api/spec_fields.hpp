// The job spec's fields, one row each (MODEL.md §10): JSON pointer, kind, unit and its SI factor,
// default, allowed range, whether it determines the consolidated specimen, meaning, and where it
// lives in JobSpec and in the engine's DirectShearSetup. Parsing and validation, to_json, to_setup
// and the JobSpec defaults (api/job_spec.cpp) and the OpenAPI schema (server/openapi.cpp) all read
// this one table, so a field is added or changed in one row.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"

namespace shearbox {

// What a field's value is, which decides how it is read, checked, written and described.
enum class FieldKind {
  preset,         // null or a preset's name; applied before every other field
  text,           // a string of at most `max` characters
  number,         // a number in [min, max]
  integer,        // an integer in [min, max]
  nullable,       // null or a number in [min, max]
  boolean,        // true or false
  displacements,  // an array of at most `max_items` shear displacements, each >= min
};

// A unit as field names and the OpenAPI x-unit spell it ("" for a ratio), and the factor that
// takes a value in it to the engine's SI unit.
struct Unit {
  const char* symbol;
  double si;
};
inline constexpr Unit kNoUnit{"", 1.0};
inline constexpr Unit kMm{"mm", 1e-3};
inline constexpr Unit kKgPerM3{"kg/m^3", 1.0};
inline constexpr Unit kGPa{"GPa", 1e9};
inline constexpr Unit kKPa{"kPa", 1e3};
inline constexpr Unit kMmPerMin{"mm/min", 1e-3 / 60.0};
inline constexpr Unit kPercent{"%", 1e-2};

// A field's place in JobSpec: read and write access to a member of type T.
template <class T>
struct SpecPlace {
  T& (*ref)(JobSpec&);
  const T& (*get)(const JobSpec&);
};
// The place's type follows the kind: preset std::optional<std::string>, text std::string,
// number and integer double, nullable std::optional<double>, boolean bool, displacements
// std::vector<double> (a row of another pairing throws std::bad_variant_access on first use).
using FieldPlace =
    std::variant<SpecPlace<std::optional<std::string>>, SpecPlace<std::string>, SpecPlace<double>,
                 SpecPlace<std::optional<double>>, SpecPlace<bool>, SpecPlace<std::vector<double>>>;
// Where to_setup puts a number or integer field's value times its unit's SI factor.
using SetupPlace = double& (*)(DirectShearSetup&);

struct SpecField {
  const char* pointer = "";  // into the request: "/name" or "/group/name"
  FieldKind kind = FieldKind::number;
  Unit unit = kNoUnit;
  nlohmann::json default_value = nullptr;  // the shipped default (a preset sets some over it)
  double min = 0.0, max = 0.0;             // the allowed closed range
  std::size_t max_items = 0;               // displacements: the most entries
  // The field is an input of generation and consolidation: the engine's specimen_key must
  // change with it, and with no other field (tests/api/test_job_spec.cpp holds them together).
  bool specimen = false;
  std::string description;
  FieldPlace place;
  SetupPlace setup = nullptr;  // null: to_setup maps the field by hand (or the engine has none)
};

// Every field, the groups' fields together and in the order their errors are reported.
const std::vector<SpecField>& spec_fields();
// The row of a JSON pointer, or null when the spec has no such field.
const SpecField* find_spec_field(std::string_view pointer);

}  // namespace shearbox
