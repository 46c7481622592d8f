#include "fabric.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace shearbox {

namespace {

// Least-squares c0 + c1 cos 2theta + c2 sin 2theta through (theta_k, value_k).
Eigen::Vector3d fit_second_order(const std::vector<double>& theta,
                                 const std::vector<double>& value) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(theta.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(theta.size()));
  for (std::size_t k = 0; k < theta.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    a(r, 0) = 1.0;
    a(r, 1) = std::cos(2.0 * theta[k]);
    a(r, 2) = std::sin(2.0 * theta[k]);
    b(r) = value[k];
  }
  return a.colPivHouseholderQr().solve(b);
}

}  // namespace

Anisotropy fit_anisotropy(const std::vector<ContactSample>& contacts, const Window& window,
                          double thickness, int bins) {
  const double pi = std::numbers::pi;
  const auto nb = static_cast<std::size_t>(bins);
  std::vector<double> count(nb, 0.0), fn_sum(nb, 0.0), fs_sum(nb, 0.0);
  Anisotropy an;
  double l_sum = 0.0;
  for (const ContactSample& c : contacts) {
    if (c.j < 0 || !window.contains(c.point)) continue;
    double th = std::atan2(c.normal.y, c.normal.x);
    if (th < 0.0) th += pi;
    auto k = static_cast<std::size_t>(th / pi * static_cast<double>(bins));
    if (k >= nb) k = 0;  // theta = pi is theta = 0
    count[k] += 1.0;
    fn_sum[k] += c.fn;
    // Shear force the first particle exerts on its partner along t = (-n.y, n.x), i.e. minus
    // the engine's ft (the force on the first particle). With this sign eqs. 4-6 hold with +a_s
    // and theta_s lines up with theta_n under shear; the reading "counter-clockwise on
    // the particle the normal points away from" would put theta_s 90 deg off (docs/ANALYSIS.md).
    fs_sum[k] -= c.ft;
    l_sum += std::hypot(c.branch.x, c.branch.y);
    an.f0 += c.fn;
    ++an.contacts;
  }
  if (an.contacts < 3) return an;
  const double n = static_cast<double>(an.contacts), width = pi / static_cast<double>(bins);
  an.l0 = l_sum / n;
  an.contact_density = n / (window.area() * thickness);

  // Contact normals: density E on [0, 2pi) integrates to 1, so on the folded half-range a bin
  // holds E * width * 2 of the contacts: E_k = count_k / (2 N width). Fit 2pi E_k.
  std::vector<double> theta(nb), density(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    theta[k] = (static_cast<double>(k) + 0.5) * width;
    density[k] = 2.0 * pi * count[k] / (2.0 * n * width);
  }
  const Eigen::Vector3d e = fit_second_order(theta, density);
  an.a = std::hypot(e(1), e(2)) / e(0);
  an.theta_a = wrap_axis_angle(0.5 * std::atan2(e(2), e(1)));

  an.bin_density = density;
  std::vector<double> th_f, fn_mean, fs_mean;
  for (std::size_t k = 0; k < nb; ++k) {
    const bool empty = count[k] == 0.0;
    an.bin_normal_force.push_back(empty ? std::nan("") : fn_sum[k] / count[k]);
    an.bin_shear_force.push_back(empty ? std::nan("") : fs_sum[k] / count[k]);
    if (empty) continue;
    th_f.push_back(theta[k]);
    fn_mean.push_back(fn_sum[k] / count[k]);
    fs_mean.push_back(fs_sum[k] / count[k]);
  }
  const Eigen::Vector3d fnc = fit_second_order(th_f, fn_mean);
  const Eigen::Vector3d fsc = fit_second_order(th_f, fs_mean);
  // The fitted f0 (the mean of the fitted normal-force curve) is the reference for all three.
  an.f0 = fnc(0);
  an.a_n = std::hypot(fnc(1), fnc(2)) / an.f0;
  an.theta_n = wrap_axis_angle(0.5 * std::atan2(fnc(2), fnc(1)));
  // f0 [a_w - a_s sin 2(theta - theta_s)] = f0 a_w + f0 a_s sin 2theta_s cos 2theta
  //                                        - f0 a_s cos 2theta_s sin 2theta.
  an.a_w = fsc(0) / an.f0;
  an.a_s = std::hypot(fsc(1), fsc(2)) / an.f0;
  an.theta_s = wrap_axis_angle(0.5 * std::atan2(fsc(1), -fsc(2)));

  const double p = 0.5 * an.contact_density * an.l0 * an.f0;
  const double cs = an.a * std::cos(2.0 * an.theta_a) + an.a_n * std::cos(2.0 * an.theta_n) +
                    an.a_s * std::cos(2.0 * an.theta_s);
  const double sn = an.a * std::sin(2.0 * an.theta_a) + an.a_n * std::sin(2.0 * an.theta_n) +
                    an.a_s * std::sin(2.0 * an.theta_s);
  an.rebuilt_stress = {p * (1.0 + 0.5 * cs), p * (1.0 - 0.5 * cs), p * 0.5 * sn};
  return an;
}

}  // namespace shearbox
