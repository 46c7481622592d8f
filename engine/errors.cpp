#include "errors.hpp"

#include <cstdio>
#include <string>

#include <sstream>

namespace shearbox {

namespace {
std::string describe(const std::string& quantity, double value, double limit, std::int64_t step,
                     const std::string& detail) {
  std::ostringstream s;
  s.precision(6);
  s << "numerical_instability: " << quantity << " = " << value << " exceeds the limit " << limit
    << " at step " << step;
  if (!detail.empty()) s << " (" << detail << ")";
  return s.str();
}
}  // namespace

NumericalInstability::NumericalInstability(std::string quantity, double value, double limit,
                                           std::int64_t step, std::string detail)
    : std::runtime_error(describe(quantity, value, limit, step, detail)),
      quantity_(std::move(quantity)),
      value_(value),
      limit_(limit),
      step_(step),
      detail_(std::move(detail)) {}

PreparationOutOfReach::PreparationOutOfReach(double target, double densest, double loosest,
                                             double closest)
    : std::runtime_error([&] {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "no preparation reaches void ratio %.4f at this stress: friction 0 gives "
                      "%.4f, the loosest preparation tried %.4f; the closest was %.4f",
                      target, densest, loosest, closest);
        return std::string(buf);
      }()),
      target_(target),
      densest_(densest),
      loosest_(loosest),
      closest_(closest) {}

}  // namespace shearbox
