#include "window_series.hpp"

#include <algorithm>

namespace shearbox {

namespace {
// Adds the lifetime of the guard to `total` (unit: s).
class BusyTimer {
 public:
  explicit BusyTimer(double& total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~BusyTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  BusyTimer(const BusyTimer&) = delete;
  BusyTimer& operator=(const BusyTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point t0_;
};
}  // namespace

GridSpec specimen_grid(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<double>& radius, double box_length, double dx, double dy) {
  double y_lo = 1e300, y_hi = -1e300;
  for (std::size_t i = 0; i < x.size(); ++i) {
    y_lo = std::min(y_lo, y[i] - radius[i]);
    y_hi = std::max(y_hi, y[i] + radius[i]);
  }
  // Half a spacing in from the box's side walls and the outermost particle surfaces, so every
  // point lies on material.
  return grid_over(0.5 * dx, box_length - 0.5 * dx, y_lo + 0.5 * dy, y_hi - 0.5 * dy, dx, dy);
}

void WindowRecorder::on_shear_start(const World& world) {
  const BusyTimer timer(busy_);
  const Particles& p = world.particles();
  if (options_.stress_and_strain) {
    const GridSpec g =
        specimen_grid(p.x, p.y, p.radius, options_.box_length, options_.grid_dx, options_.grid_dy);
    grid_ = std::make_unique<StrainGrid>(g, ParticleState{p.x, p.y, p.theta}, p.radius);
  }
}

const WindowRecorder::Frame* WindowRecorder::frame(std::size_t k) const {
  for (const Frame& f : frames_)
    if (f.k == k) return &f;
  return nullptr;
}

void WindowRecorder::on_record(const World& world, std::size_t k, double u) {
  const BusyTimer timer(busy_);
  WindowRecord rec;
  rec.displacement = u;
  const Window window = shear_window(options_.box_length, options_.window_height, u);
  world.contact_samples(contacts_);
  if (options_.stress_and_strain)
    rec.stress = stress_state(average_stress(contacts_, window, options_.thickness));
  if (options_.anisotropy)
    rec.fabric = fit_anisotropy(contacts_, window, options_.thickness, options_.fabric_bins);
  records_.push_back(rec);
  count_ = k + 1;
  if (!grid_) return;
  const Particles& p = world.particles();
  Frame f{k, u, {}, {}};
  grid_->displacement(ParticleState{p.x, p.y, p.theta}, f.ux, f.uy);
  frames_.push_back(std::move(f));
  const std::size_t m = options_.increment_half_records;
  while (frames_.size() > 2 * m + 1) frames_.pop_front();
  // The record m back now has its whole forward span.
  while (next_centre_ + m <= k) assign_increment(next_centre_++);
}

void WindowRecorder::finish() {
  const BusyTimer timer(busy_);
  if (!grid_) return;
  while (next_centre_ < count_) assign_increment(next_centre_++);
}

void WindowRecorder::assign_increment(std::size_t c) {
  const std::size_t m = options_.increment_half_records;
  const std::size_t lo = c > m ? c - m : 0, hi = std::min(c + m, count_ - 1);
  const Frame* a = frame(lo);
  const Frame* b = frame(hi);
  const Frame* mid = frame(c);
  if (!a || !b || !mid || hi == lo) return;
  const GridSpec& g = grid_->grid();
  std::vector<double> dux(g.size()), duy(g.size());
  for (std::size_t q = 0; q < g.size(); ++q) {
    dux[q] = b->ux[q] - a->ux[q];
    duy[q] = b->uy[q] - a->uy[q];
  }
  // Small strain is linear in the displacement: the increment's strain is the strain increment.
  const Gradient h = displacement_gradient(g, dux, duy);
  const Window window = shear_window(options_.box_length, options_.window_height, mid->u);
  std::size_t n = 0;
  const Sym2 de = window_mean_small_strain(g, h, mid->ux, mid->uy, window, &n);
  if (n == 0) return;
  const Dilatancy d = dilatancy(de, records_[c].stress);
  if (d.d_gamma > 0.0) records_[c].dilatancy = d;
}

}  // namespace shearbox
