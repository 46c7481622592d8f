#include "errors.hpp"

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

}  // namespace shearbox
