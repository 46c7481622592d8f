// The specimen cache (docs/NUMERICS.md §9): a test that restores its consolidated specimen gives
// the same records, bit for bit, as one that makes it, and a key separates specimens that differ.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "api/job_spec.hpp"
#include "api/specimen_store.hpp"
#include "engine/direct_shear.hpp"
#include "engine/errors.hpp"
#include "support/small_preset_d.hpp"
#include "support/temp_dir.hpp"

using namespace shearbox;

namespace {

class MemoryCache final : public SpecimenCache {
 public:
  std::optional<SpecimenCheckpoint> load(const std::string& key) override {
    std::lock_guard lock(mutex_);
    const auto it = entries_.find(key);
    if (it == entries_.end()) return std::nullopt;
    ++hits;
    return decode_checkpoint(it->second);  // through the byte form, as a real store does
  }
  void store(const SpecimenCheckpoint& c) override {
    std::lock_guard lock(mutex_);
    entries_[c.key] = encode_checkpoint(c);
    ++stores;
  }
  int hits = 0, stores = 0;

 private:
  std::mutex mutex_;
  std::map<std::string, std::string> entries_;
};

DirectShearSetup small_setup(double max_displacement_mm, int threads = 1) {
  nlohmann::json request = test::small_preset_d(max_displacement_mm, {16, 10});
  request["numerics"]["threads"] = threads;
  return to_setup(parse_job_spec(request));
}

void check_same_records(const DirectShearResult& a, const DirectShearResult& b) {
  REQUIRE(a.records.size() == b.records.size());
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const ShearRecord &p = a.records[k], &q = b.records[k];
    CHECK(p.displacement == q.displacement);
    CHECK(p.shear_force == q.shear_force);
    CHECK(p.normal_force == q.normal_force);
    CHECK(p.vertical_displacement == q.vertical_displacement);
    CHECK(p.platen_rotation == q.platen_rotation);
    CHECK(p.boundary_work == q.boundary_work);
    CHECK(p.elastic_energy == q.elastic_energy);
  }
  CHECK(a.steps == b.steps);
  CHECK(a.specimen.porosity == b.specimen.porosity);
  CHECK(a.specimen.consolidation_steps == b.specimen.consolidation_steps);
  CHECK(a.x0 == b.x0);
}

}  // namespace

TEST_CASE("a cached specimen gives the same test, bit for bit, on 1 and 2 threads") {
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    const DirectShearSetup s = small_setup(0.6, threads);
    const auto plain = run_direct_shear(s, {});
    MemoryCache cache;
    const auto first = run_direct_shear(s, {}, nullptr, &cache);
    const auto second = run_direct_shear(s, {}, nullptr, &cache);
    REQUIRE(plain);
    REQUIRE(first);
    REQUIRE(second);
    CHECK(cache.stores == 1);
    CHECK(cache.hits == 1);
    CHECK_FALSE(first->specimen_from_cache);
    CHECK(second->specimen_from_cache);
    check_same_records(*plain, *first);
    check_same_records(*plain, *second);
  }
}

TEST_CASE("a shearing-stage change reuses the specimen, a specimen change does not") {
  MemoryCache cache;
  DirectShearSetup base = small_setup(0.4);
  REQUIRE(run_direct_shear(base, {}, nullptr, &cache));

  DirectShearSetup sheared = base;  // another test on the same specimen
  sheared.max_displacement = 0.8e-3;
  sheared.material.friction = 0.3;
  sheared.shear_velocity *= 2.0;
  sheared.record_interval *= 2.0;
  sheared.shear_time_step_safety = 0.25;
  CHECK(specimen_key(sheared) == specimen_key(base));
  const auto reused = run_direct_shear(sheared, {}, nullptr, &cache);
  REQUIRE(reused);
  CHECK(reused->specimen_from_cache);
  check_same_records(*run_direct_shear(sheared, {}), *reused);

  for (auto change : std::initializer_list<void (*)(DirectShearSetup&)>{
           [](DirectShearSetup& s) { s.seed = 2; },
           [](DirectShearSetup& s) { s.normal_stress = 50e3; },
           [](DirectShearSetup& s) { s.consolidation_friction = 0.3; },
           [](DirectShearSetup& s) { s.growth_friction = 0.3; },
           [](DirectShearSetup& s) { s.growth_stress_fraction = 0.2; },
           [](DirectShearSetup& s) {
             s.target_void_ratio = 0.15;
             s.target_void_ratio_tolerance = 0.004;
           },
           [](DirectShearSetup& s) { s.material.rolling_friction = 0.2; },
           [](DirectShearSetup& s) { s.time_step_safety = 0.4; },
           [](DirectShearSetup& s) { s.threads = 2; },
           [](DirectShearSetup& s) { s.box_length *= 1.01; }}) {
    DirectShearSetup other = base;
    change(other);
    CHECK(specimen_key(other) != specimen_key(base));
  }
  CHECK(specimen_key(base).find(std::string(engine_fingerprint())) != std::string::npos);
}

TEST_CASE("a shearing-stage time-step safety shears the same specimen at a finer step") {
  const DirectShearSetup shipped = small_setup(0.3);  // shears at 0.8 (size ratio 3)
  REQUIRE(shipped.shear_time_step_safety == 0.8);
  DirectShearSetup base = shipped;  // shears at the consolidation's own safety, 0.5
  base.shear_time_step_safety = 0.0;
  const auto coarse = run_direct_shear(base, {});
  DirectShearSetup same = base;  // the consolidation's own safety, given again: nothing changes
  same.shear_time_step_safety = base.time_step_safety;
  const auto again = run_direct_shear(same, {});
  DirectShearSetup fine = base;
  fine.shear_time_step_safety = 0.25;
  const auto finer = run_direct_shear(fine, {});
  const auto coarser = run_direct_shear(shipped, {});
  REQUIRE(coarse);
  REQUIRE(again);
  REQUIRE(finer);
  REQUIRE(coarser);
  check_same_records(*coarse, *again);
  // The shipped 0.8: the same specimen, 0.5/0.8 of the shearing steps.
  CHECK(coarser->specimen.porosity == coarse->specimen.porosity);
  CHECK(coarser->specimen.consolidation_steps == coarse->specimen.consolidation_steps);
  CHECK(coarser->x0 == coarse->x0);
  CHECK(static_cast<double>(coarser->shear_steps) / static_cast<double>(coarse->shear_steps) ==
        doctest::Approx(0.5 / 0.8).epsilon(0.05).scale(0.0));
  CHECK(coarser->time_step / coarse->time_step == doctest::Approx(1.6).epsilon(0.05).scale(0.0));
  // The same specimen (consolidation untouched), sheared with about half the step: the shear
  // stage takes about twice the steps and the last step is about half.
  CHECK(finer->specimen.porosity == coarse->specimen.porosity);
  CHECK(finer->specimen.consolidation_steps == coarse->specimen.consolidation_steps);
  CHECK(finer->x0 == coarse->x0);
  CHECK(static_cast<double>(finer->shear_steps) / static_cast<double>(coarse->shear_steps) ==
        doctest::Approx(2.0).epsilon(0.1));
  CHECK(finer->time_step / coarse->time_step == doctest::Approx(0.5).epsilon(0.1));
  fine.shear_time_step_safety = 2.5;
  CHECK_THROWS_AS(run_direct_shear(fine, {}), InvalidSetup);
}

TEST_CASE("checkpoint bytes: damaged or foreign bytes are refused, not half-read") {
  const DirectShearSetup s = small_setup(0.2);
  MemoryCache cache;
  REQUIRE(run_direct_shear(s, {}, nullptr, &cache));
  const auto c = cache.load(specimen_key(s));
  REQUIRE(c);
  const std::string bytes = encode_checkpoint(*c);
  CHECK(decode_checkpoint(bytes).has_value());
  CHECK_FALSE(decode_checkpoint(bytes.substr(0, bytes.size() - 1)).has_value());
  CHECK_FALSE(decode_checkpoint(bytes.substr(0, bytes.size() / 2)).has_value());
  CHECK_FALSE(decode_checkpoint(bytes + "x").has_value());
  CHECK_FALSE(decode_checkpoint("").has_value());
  std::string wrong_magic = bytes;
  wrong_magic[0] = 'X';
  CHECK_FALSE(decode_checkpoint(wrong_magic).has_value());
}

TEST_CASE("directory cache: stores, finds, evicts the least recently used, survives junk") {
  test::TempDir dir;
  DirectorySpecimenCache cache(dir.path() / "specimens", 2);
  const DirectShearSetup s = small_setup(0.2);
  const auto made = run_direct_shear(s, {}, nullptr, &cache);
  REQUIRE(made);
  CHECK(cache.stats().stores == 1);
  const auto again = run_direct_shear(s, {}, nullptr, &cache);
  REQUIRE(again);
  CHECK(again->specimen_from_cache);
  CHECK(cache.stats().hits == 1);
  check_same_records(*made, *again);

  // A damaged file is a miss, and the run makes (and stores) the specimen again.
  { std::ofstream(cache.path_for(specimen_key(s)), std::ios::trunc) << "not a specimen"; }
  const auto remade = run_direct_shear(s, {}, nullptr, &cache);
  REQUIRE(remade);
  CHECK_FALSE(remade->specimen_from_cache);
  check_same_records(*made, *remade);

  // Capacity 2: a third specimen evicts the oldest.
  SpecimenCheckpoint fake = *cache.load(specimen_key(s));
  for (const char* key : {"k1", "k2", "k3"}) {
    fake.key = key;
    cache.store(fake);
  }
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "specimens"))
    files += e.path().extension() == ".specimen";
  CHECK(files == 2);
  CHECK(cache.load("k3").has_value());
}

TEST_CASE("automatic threads: one per 4000 particles, within [1, cores]") {
  CHECK(automatic_threads(0) == 1);
  CHECK(automatic_threads(3999) == 1);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CHECK(automatic_threads(8000) == std::min(2, cores));
  CHECK(automatic_threads(1000000) == cores);
  JobSpec d = parse_job_spec({{"preset", "D"}});
  CHECK(d.numerics.threads == 0);
  CHECK(to_setup(d).threads == std::min(2, cores));  // 9 693 particles
  d.numerics.threads = 1;
  CHECK(to_setup(d).threads == 1);
}
