// The window measurements taken at every record of the shearing stage (MODEL.md §7.1-§7.4):
// a ShearObserver the job runner hands to the engine when the spec asks for them.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "analysis/dilatancy.hpp"
#include "analysis/fabric.hpp"
#include "analysis/strain_grid.hpp"
#include "analysis/window_stress.hpp"
#include "engine/direct_shear.hpp"

namespace shearbox {

struct WindowOptions {
  double box_length = 0.088;                   // L (unit: m)
  double window_height = 0.028;                // (unit: m)
  double thickness = 1.0;                      // b (unit: m)
  double grid_dx = 0.64e-3, grid_dy = 0.7e-3;  // strain grid spacing (unit: m)
  bool stress_and_strain = true;  // spec analysis.window: stress, strain increments, angles
  bool anisotropy = true;         // spec analysis.anisotropy
  // [choice] Strain increments are taken between the records m before and m after the one they
  // are assigned to, m = span / record interval: the same +-0.25 mm as the boundary's psi.
  std::size_t increment_half_records = 5;
  int fabric_bins = 36;
};

struct WindowRecord {
  double displacement = 0.0;           // u (unit: m)
  StressState stress;                  // when stress_and_strain
  std::optional<Dilatancy> dilatancy;  // when stress_and_strain and the increment has shear
  std::optional<Anisotropy> fabric;    // when anisotropy
};

// Builds the strain grid over the reference configuration: x over the box, y over the extent of
// the particles (grid spacing from the options).
GridSpec specimen_grid(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<double>& radius, double box_length, double dx, double dy);

class WindowRecorder final : public ShearObserver {
 public:
  explicit WindowRecorder(const WindowOptions& options) : options_(options) {}
  void on_shear_start(const World& world) override;
  void on_record(const World& world, std::size_t k, double u) override;
  // Assigns the increments of the last records (their forward span is cut at the last record).
  void finish();
  const std::vector<WindowRecord>& records() const { return records_; }
  const WindowOptions& options() const { return options_; }
  // Wall time spent in this observer (unit: s): the cost of the window analyses during the run.
  double busy_seconds() const { return busy_; }

 private:
  struct Frame {
    std::size_t k;
    double u;
    std::vector<double> ux, uy;
  };
  void assign_increment(std::size_t centre);
  const Frame* frame(std::size_t k) const;

  WindowOptions options_;
  std::unique_ptr<StrainGrid> grid_;
  std::deque<Frame> frames_;  // the last 2m + 1 records' grid displacements
  std::vector<WindowRecord> records_;
  std::vector<ContactSample> contacts_;  // scratch, reused between records
  std::size_t next_centre_ = 0;
  std::size_t count_ = 0;
  double busy_ = 0.0;
};

// Several observers on one run (e.g. several window heights in a benchmark).
class ObserverFan final : public ShearObserver {
 public:
  void add(ShearObserver* o) { observers_.push_back(o); }
  void on_shear_start(const World& w) override {
    for (ShearObserver* o : observers_) o->on_shear_start(w);
  }
  void on_record(const World& w, std::size_t k, double u) override {
    for (ShearObserver* o : observers_) o->on_record(w, k, u);
  }

 private:
  std::vector<ShearObserver*> observers_;
};

}  // namespace shearbox
