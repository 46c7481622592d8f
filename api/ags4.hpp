// AGS4 export of a job or a series (issue 25): the exchange format of site-investigation
// databases (AGS 4, the Association of Geotechnical and Geoenvironmental Specialists). A file
// is groups of comma-separated, double-quoted rows ending in CR LF, a blank line between
// groups; each group is a GROUP row, then HEADING, UNIT and TYPE rows with one field per
// heading, then its DATA rows. Every unit used is listed in the UNIT group, every type in
// TYPE, every abbreviation (type PA) in ABBR; only ASCII is allowed and a quote inside a value
// is doubled. Numbers are written as their declared type says: nDP with n decimals, nSF with
// n significant figures.
//
// Groups written: PROJ, TRAN (mandatory), LOCA and SAMP (the parents the shear box groups'
// keys refer to), SHBG (one row: the test, with the envelope's c' and phi'), SHBT (one row per
// specimen), ABBR, TYPE, UNIT. Headings come in the AGS dictionary's order; the types of SHBT
// are the dictionary's suggested ones. docs/SERVICE.md "AGS4 export" lists what goes where.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/series_envelope.hpp"

namespace shearbox {

struct Ags4Specimen {
  SeriesMember member;
  // The vertical displacement where the critical-state mean begins (from the curves), for
  // SHBT_RDIN; none when the curves are not at hand.
  std::optional<double> critical_vertical_displacement_mm;
};

struct Ags4Export {
  std::string sample_id;                // the series' or the job's id (SAMP_ID)
  std::string label;                    // the user's label (PROJ_NAME)
  std::string date;                     // yyyy-mm-dd of the export (TRAN_DATE)
  std::string producer;                 // "shearbox 0.1.0" (TRAN_PROD)
  double particle_density_kg_m3 = 0.0;  // the spec's material density, for SHBT_BDEN
  std::vector<Ags4Specimen> specimens;  // ascending normal stress
  nlohmann::json envelope;              // envelope_document() of a series; null for a single job
};

// The file's text (CR LF line ends).
std::string write_ags4(const Ags4Export& data);

// The vertical displacement of the first record at or past `displacement_mm` in a curves
// document ({"columns": {"displacement_mm": [...], "vertical_displacement_mm": [...]}}).
std::optional<double> vertical_displacement_at(const nlohmann::json& curves,
                                               double displacement_mm);

// A number in an AGS4 type: "2DP" -> two decimals, "2SF" -> two significant figures. Throws
// std::invalid_argument for another type.
std::string ags4_number(double value, const std::string& type);

}  // namespace shearbox
