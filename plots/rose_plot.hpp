// Rose diagrams of the contact fabric at peak (MODEL.md §7.4, paper eqs. 2-7): the binned
// values of contact-normal density, mean normal force or mean shear force against the contact
// normal's angle, as sectors, with the fitted second-order Fourier series as a curve. The data
// are pi-periodic (normals folded into [0, pi)), so both halves of the rose are drawn.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace shearbox::plots {

struct RosePlotSpec {
  std::string title;
  std::string quantity;                         // the radial axis' label with its unit
  std::vector<double> theta_deg;                // bin centres in [0, 180), equal widths
  std::vector<double> values;                   // per bin; NaN for a bin without contacts
  std::function<double(double theta_rad)> fit;  // the fitted series; empty for none
  std::string fit_name;                         // its legend text
  bool signed_values = false;  // shear force: radius |value|, the sign shown by the fill
};

std::string draw_rose(const RosePlotSpec& spec);

}  // namespace shearbox::plots
