// The energy terms of the shearing stage per record (MODEL.md §8): what the balance
// work in = stored + dissipated + residual is made of, each counted from the first record as the
// engine's balance is (engine/direct_shear.hpp, energy_residual).
#pragma once

#include <vector>

#include "engine/direct_shear.hpp"

namespace shearbox {

// One record's terms (unit: J); the kinetic and elastic energies are the stored ones at the
// record, the others accumulate from the first record.
struct EnergyPoint {
  double boundary_work_J, kinetic_energy_J, elastic_energy_J;
  double normal_dissipation_J, tangential_dissipation_J, rolling_dissipation_J;
  double energy_residual_J;
};

std::vector<EnergyPoint> energy_curves(const std::vector<ShearRecord>& records);

}  // namespace shearbox
