#include "analysis/energy_curves.hpp"

namespace shearbox {

std::vector<EnergyPoint> energy_curves(const std::vector<ShearRecord>& records) {
  std::vector<EnergyPoint> out;
  if (records.empty()) return out;
  const ShearRecord& r0 = records.front();
  out.reserve(records.size());
  for (const ShearRecord& q : records)
    out.push_back({q.boundary_work - r0.boundary_work, q.kinetic_energy, q.elastic_energy,
                   q.normal_dissipation - r0.normal_dissipation,
                   q.tangential_dissipation - r0.tangential_dissipation,
                   q.rolling_dissipation - r0.rolling_dissipation, energy_residual(r0, q)});
  return out;
}

}  // namespace shearbox
