// The small preset-D job of the tests and benches: preset D (MODEL.md §2.3) on a small box with a
// short test, so a run takes seconds. A caller varies the displacement and the box here and adds
// any other field to the returned request.
#pragma once

#include <nlohmann/json.hpp>

namespace shearbox::test {

struct Box {
  double length_mm, height_mm;
};
// About 600 disks (MODEL.md §2.2): ~2 s of engine time per 0.3 mm in Release.
inline constexpr Box kSmallBox{22, 14};
// About 350 disks: the smallest box for 8 largest diameters (8.4 mm) with room to shear.
inline constexpr Box kTinyBox{16, 11};

inline nlohmann::json small_preset_d(double max_displacement_mm = 0.3, Box box = kSmallBox) {
  return {{"preset", "D"},
          {"specimen", {{"box_length_mm", box.length_mm}, {"box_height_mm", box.height_mm}}},
          {"test", {{"max_displacement_mm", max_displacement_mm}}}};
}

}  // namespace shearbox::test
