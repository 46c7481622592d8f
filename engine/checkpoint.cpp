#include "checkpoint.hpp"

#include <cstring>
#include <type_traits>

#include "engine_fingerprint.hpp"

namespace shearbox {

namespace {

constexpr char kMagic[8] = {'S', 'B', 'S', 'P', 'E', 'C', 'I', 'M'};
constexpr std::uint32_t kFormat = 3;  // 2: SpecimenState::order_psi6; 3: Particles::contacts

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    out_.append(s);
  }
  void flag(bool b) { pod(static_cast<std::uint8_t>(b ? 1 : 0)); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == in_.size(); }
  template <class T>
  void pod(T& v) {
    if (!take(sizeof(T))) return;
    std::memcpy(&v, in_.data() + pos_ - sizeof(T), sizeof(T));
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (!ok_ || n > (in_.size() - pos_) / sizeof(T)) {
      ok_ = false;
      return;
    }
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), in_.data() + pos_, n * sizeof(T));  // data() may be null
    pos_ += n * sizeof(T);
  }
  void flag(bool& b) {  // a byte, not a bool: any stored value reads as a valid bool
    std::uint8_t v = 0;
    pod(v);
    b = v != 0;
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return;
    }
    s.assign(in_.data() + pos_, n);
    pos_ += n;
  }

 private:
  bool take(std::size_t n) {
    if (!ok_ || in_.size() - pos_ < n) return ok_ = false;
    pos_ += n;
    return true;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// One field list for both directions, so encode and decode cannot drift apart.
template <class IO, class C>
void fields(IO& io, C& c) {
  io.str(c.key);
  auto& p = c.world.particles;
  for (auto* v :
       {&p.x, &p.y, &p.vx, &p.vy, &p.theta, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius, &p.mass,
        &p.inv_mass, &p.inv_inertia, &p.contacts, &p.applied_fx, &p.applied_fy, &p.applied_torque})
    io.vec(*v);
  io.flag(p.has_applied_loads);
  io.vec(c.world.bodies);
  for (auto* l : {&c.world.pairs, &c.world.wall_pairs}) {
    io.vec(l->start);
    io.vec(l->other);
    io.vec(l->ft);
    io.vec(l->mr);
    io.vec(l->touching);
  }
  io.vec(c.world.x_built);
  io.vec(c.world.y_built);
  io.pod(c.world.wall_moved);
  io.pod(c.world.max_drift2);
  io.pod(c.world.skin);
  io.pod(c.world.dt);
  io.pod(c.world.time);
  io.pod(c.world.steps);
  io.flag(c.world.rolling);
  io.pod(c.world.last);
  io.pod(c.servo_v_integral);
  io.pod(c.servo_w_integral);
  io.pod(c.specimen);
  io.pod(c.seconds);
}

}  // namespace

std::string_view engine_fingerprint() { return SHEARBOX_ENGINE_FINGERPRINT; }

std::string encode_checkpoint(const SpecimenCheckpoint& checkpoint) {
  Writer w;
  w.pod(kMagic);
  w.pod(kFormat);
  fields(w, checkpoint);
  return w.take();
}

std::optional<SpecimenCheckpoint> decode_checkpoint(std::string_view bytes) {
  Reader r(bytes);
  char magic[8] = {};
  std::uint32_t format = 0;
  r.pod(magic);
  r.pod(format);
  if (!r.ok() || std::memcmp(magic, kMagic, sizeof kMagic) != 0 || format != kFormat)
    return std::nullopt;
  SpecimenCheckpoint c;
  fields(r, c);
  if (!r.ok() || !r.at_end()) return std::nullopt;
  const std::size_t n = c.world.particles.x.size();
  for (const auto* v : {&c.world.particles.y, &c.world.particles.vx, &c.world.particles.vy,
                        &c.world.particles.theta, &c.world.particles.omega, &c.world.particles.fx,
                        &c.world.particles.fy, &c.world.particles.torque, &c.world.particles.radius,
                        &c.world.particles.mass, &c.world.particles.inv_mass,
                        &c.world.particles.inv_inertia, &c.world.particles.contacts})
    if (v->size() != n) return std::nullopt;
  for (const ContactList* l : {&c.world.pairs, &c.world.wall_pairs}) {
    if (l->start.size() != n + 1 || l->start.back() != l->other.size() ||
        l->ft.size() != l->other.size() || (!l->mr.empty() && l->mr.size() != l->other.size()) ||
        (!l->touching.empty() && l->touching.size() != l->other.size()))
      return std::nullopt;
    for (std::size_t i = 0; i < n; ++i)
      if (l->start[i] > l->start[i + 1]) return std::nullopt;
  }
  for (const std::uint32_t j : c.world.pairs.other)
    if (j >= n) return std::nullopt;
  return c;
}

}  // namespace shearbox
