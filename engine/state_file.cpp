#include "state_file.hpp"

#include <iomanip>
#include <sstream>

#include "input_error.hpp"
#include "text_file.hpp"

namespace granbend {

namespace {
const char* damping_name(DampingStyle d) {
  switch (d) {
    case DampingStyle::None: return "none";
    case DampingStyle::CundallLocal: return "local";
    case DampingStyle::GlobalViscous: return "viscous";
  }
  return "none";
}

class Reader {
 public:
  Reader(const std::string& text, std::string source) : in_(text), source_(std::move(source)) {}
  void expect(const std::string& word) {
    std::string w;
    if (!(in_ >> w) || w != word) fail("expected '" + word + "'" + (w.empty() ? "" : ", got '" + w + "'"));
  }
  template <class T>
  T read(const char* what) {
    T v{};
    if (!(in_ >> v)) fail(std::string("expected ") + what);
    return v;
  }
  std::string word(const char* what) { return read<std::string>(what); }
  [[noreturn]] void fail(const std::string& msg) {
    throw InputError(source_ + ": state file, near byte " + std::to_string(static_cast<long long>(in_.tellg())) +
                     ": " + msg);
  }

 private:
  std::istringstream in_;
  std::string source_;
};
}  // namespace

std::string serialize_state(const World& w) {
  std::ostringstream out;
  out << std::setprecision(17);
  const WorldParams& p = w.params;
  out << "granbend-state " << kStateFormatVersion << '\n';
  out << "time " << w.time << " step " << w.step_count << " dt " << w.dt << '\n';
  out << "law " << p.law.kn << ' ' << p.law.kt << ' ' << p.law.mu << ' ' << p.law.normal_damping_ratio << ' '
      << p.law.tangential_damping_ratio << '\n';
  out << "params " << p.density << ' ' << p.time_step_factor << ' ' << damping_name(p.damping) << ' '
      << p.damping_coefficient << ' ' << p.skin << ' ' << p.overlap_limit << '\n';
  out << "cell " << (w.cell.periodic ? 1 : 0) << ' ' << w.cell.lx << ' ' << w.cell.ly << ' ' << w.cell.lx_rate << ' '
      << w.cell.ly_rate << '\n';
  out << "shapes " << w.shape_specs.size() << '\n';
  for (const ShapeSpec& s : w.shape_specs) {
    out << to_string(s.kind);
    if (s.kind == ShapeKind::Oval) out << ' ' << s.oval.aspect_ratio << ' ' << s.oval.end_radius_factor;
    if (s.kind == ShapeKind::Nobby)
      out << ' ' << s.nobby.satellites << ' ' << s.nobby.satellite_radius_ratio << ' '
          << s.nobby.satellite_distance_ratio;
    out << '\n';
  }
  const Particles& q = w.particles;
  out << "particles " << q.count() << '\n';
  for (std::size_t i = 0; i < q.count(); ++i)
    out << int(q.shape[i]) << ' ' << q.size[i] << ' ' << q.x[i] << ' ' << q.y[i] << ' ' << q.theta[i] << ' ' << q.vx[i]
        << ' ' << q.vy[i] << ' ' << q.w[i] << ' ' << int(q.dof[i]) << '\n';
  out << "pairs " << w.pair_list.pairs.size() << '\n';
  for (const NeighborPair& pr : w.pair_list.pairs) {
    out << pr.i << ' ' << pr.j << ' ' << int(pr.shift_x) << ' ' << int(pr.shift_y) << ' ' << int(pr.slot_count);
    for (int s = 0; s < pr.slot_count; ++s)
      out << ' ' << pr.slots[s].group_i << ' ' << pr.slots[s].group_j << ' ' << pr.slots[s].tangential_spring;
    out << '\n';
  }
  out << "end\n";
  return out.str();
}

World deserialize_state(const std::string& text, const std::string& source) {
  Reader r(text, source);
  r.expect("granbend-state");
  const int version = r.read<int>("the format version");
  if (version != kStateFormatVersion && version != 1)
    r.fail("format version " + std::to_string(version) + " is not supported (expected 1 or " +
           std::to_string(kStateFormatVersion) + ")");
  World w;
  r.expect("time");
  w.time = r.read<double>("time");
  r.expect("step");
  w.step_count = r.read<std::uint64_t>("step");
  r.expect("dt");
  const double dt = r.read<double>("dt");
  WorldParams& p = w.params;
  r.expect("law");
  p.law.kn = r.read<double>("kn");
  p.law.kt = r.read<double>("kt");
  p.law.mu = r.read<double>("mu");
  p.law.normal_damping_ratio = r.read<double>("normal_damping_ratio");
  p.law.tangential_damping_ratio = r.read<double>("tangential_damping_ratio");
  r.expect("params");
  p.density = r.read<double>("density");
  p.time_step_factor = r.read<double>("time_step_factor");
  const std::string damping = r.word("damping style");
  if (damping == "none") p.damping = DampingStyle::None;
  else if (damping == "local") p.damping = DampingStyle::CundallLocal;
  else if (damping == "viscous") p.damping = DampingStyle::GlobalViscous;
  else r.fail("damping style '" + damping + "': expected none, local or viscous");
  p.damping_coefficient = r.read<double>("damping_coefficient");
  p.skin = r.read<double>("skin");
  p.overlap_limit = r.read<double>("overlap_limit");
  try {
    check_params(p);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  r.expect("cell");
  w.cell.periodic = r.read<int>("periodic flag") != 0;
  w.cell.lx = r.read<double>("lx");
  w.cell.ly = r.read<double>("ly");
  if (version >= 2) {  // the cell's motion (version 1 states were saved at rest)
    w.cell.lx_rate = r.read<double>("lx_rate");
    w.cell.ly_rate = r.read<double>("ly_rate");
  }
  r.expect("shapes");
  const auto nshapes = r.read<std::size_t>("shape count");
  for (std::size_t k = 0; k < nshapes; ++k) {
    ShapeSpec s;
    const std::string kind = r.word("shape kind");
    if (!parse_shape_kind(kind, s.kind)) r.fail("shape kind '" + kind + "': expected circle, oval or nobby");
    if (s.kind == ShapeKind::Oval) {
      s.oval.aspect_ratio = r.read<double>("oval aspect ratio");
      s.oval.end_radius_factor = r.read<double>("oval end radius factor");
    } else if (s.kind == ShapeKind::Nobby) {
      s.nobby.satellites = r.read<int>("nobby satellites");
      s.nobby.satellite_radius_ratio = r.read<double>("nobby satellite radius ratio");
      s.nobby.satellite_distance_ratio = r.read<double>("nobby satellite distance ratio");
    }
    try {
      add_shape(w, s);
    } catch (const std::invalid_argument& e) {
      r.fail(e.what());
    }
  }
  r.expect("particles");
  const auto n = r.read<std::size_t>("particle count");
  for (std::size_t i = 0; i < n; ++i) {
    const int shape = r.read<int>("shape index");
    if (shape < 0 || shape >= static_cast<int>(nshapes)) r.fail("shape index " + std::to_string(shape) + " out of range");
    const double size = r.read<double>("size");
    const double x = r.read<double>("x"), y = r.read<double>("y"), th = r.read<double>("theta");
    try {
      add_particle(w, shape, size, {x, y}, th);
    } catch (const std::exception& e) {
      r.fail("particle " + std::to_string(i) + ": " + e.what());
    }
    w.particles.vx[i] = r.read<double>("vx");
    w.particles.vy[i] = r.read<double>("vy");
    w.particles.w[i] = r.read<double>("w");
    w.particles.dof[i] = static_cast<std::uint8_t>(r.read<int>("dof flags"));
  }
  r.expect("pairs");
  const auto npairs = r.read<std::size_t>("pair count");
  w.pair_list.pairs.resize(npairs);
  for (std::size_t k = 0; k < npairs; ++k) {
    NeighborPair& pr = w.pair_list.pairs[k];
    pr.i = r.read<std::uint32_t>("pair i");
    pr.j = r.read<std::uint32_t>("pair j");
    if (pr.i >= n || pr.j >= n || pr.i >= pr.j) r.fail("pair " + std::to_string(k) + " has bad particle indices");
    pr.shift_x = static_cast<std::int8_t>(r.read<int>("shift_x"));
    pr.shift_y = static_cast<std::int8_t>(r.read<int>("shift_y"));
    const int slots = r.read<int>("slot count");
    if (slots < 0 || slots > kMaxContactsPerPair) r.fail("pair " + std::to_string(k) + " has a bad slot count");
    pr.slot_count = static_cast<std::uint8_t>(slots);
    for (int s = 0; s < slots; ++s) {
      pr.slots[s].group_i = static_cast<std::int16_t>(r.read<int>("group_i"));
      pr.slots[s].group_j = static_cast<std::int16_t>(r.read<int>("group_j"));
      pr.slots[s].tangential_spring = r.read<double>("tangential spring");
    }
  }
  r.expect("end");
  w.dt = dt;
  // The list is rebuilt on the next step; the history carries over by (i, j).
  w.pair_list.valid = false;
  return w;
}

void save_state(const World& world, const std::string& path) { write_file_atomically(path, serialize_state(world)); }

World load_state(const std::string& path) { return deserialize_state(read_file(path), path); }

}  // namespace granbend
