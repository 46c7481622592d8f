// Specimen checkpoints: the state of a direct shear test at the end of consolidation, so that a
// later test on the same specimen (differing only in its shearing stage) starts from it instead of
// generating and consolidating again (docs/NUMERICS.md §9). The engine defines what a checkpoint
// holds and its byte format; where checkpoints are kept is the caller's business (SpecimenCache).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "world.hpp"

namespace shearbox {

// What a direct shear test measured of its specimen at the end of consolidation.
struct SpecimenState {
  std::size_t particle_count = 0;
  double porosity = 0.0, void_ratio = 0.0, coordination_number = 0.0;
  // Bond-orientational order of the contact network, mean |psi6| (packing.hpp): ~1 for a
  // hexagonal crystal, ~0.4-0.5 for a disordered packing.
  double order_psi6 = 0.0;
  double height = 0.0;            // between the mean lines of the two sawtooth surfaces (m)
  double normal_stress = 0.0;     // measured at the end of consolidation (Pa)
  double unbalanced_ratio = 0.0;  // at the end of consolidation
  std::int64_t consolidation_steps = 0;
  // The preparation that made it (docs/SCENE.md): the frictions of growth and consolidation, and
  // how many preparations a target void ratio took (1 without a target).
  double growth_friction = 0.0, consolidation_friction = 0.0;
  std::int64_t preparation_tries = 1;
};

struct SpecimenCheckpoint {
  std::string key;  // specimen_key() of the setup that made it
  WorldState world;
  double servo_v_integral = 0.0, servo_w_integral = 0.0;  // the platen servo's memory
  SpecimenState specimen;
  double seconds = 0.0;  // wall time generation and consolidation took
};

// The engine's fingerprint (a hash of its sources at build time): part of every key, so a
// checkpoint never outlives the code that made it.
std::string_view engine_fingerprint();

// Byte form: magic, format version, then the fields; native byte order and doubles (a cache is
// local to one machine). decode returns nothing for anything it cannot read completely.
std::string encode_checkpoint(const SpecimenCheckpoint& checkpoint);
std::optional<SpecimenCheckpoint> decode_checkpoint(std::string_view bytes);

// Where checkpoints are kept (a directory, memory, ...). Implementations must be safe to call
// from several runs at once. A failing store is not an error of the run: it is skipped.
class SpecimenCache {
 public:
  virtual ~SpecimenCache() = default;
  virtual std::optional<SpecimenCheckpoint> load(const std::string& key) = 0;
  virtual void store(const SpecimenCheckpoint& checkpoint) = 0;
};

}  // namespace shearbox
