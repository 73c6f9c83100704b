// Small deterministic engine worlds for the scene tests: hand-placed clusters of each shape, and
// a tiny packing (about 60 circles) made periodic, then flexible, relaxed, with an RVE and a
// bending probe (rotation field). Each is built in well under a second.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/state_file.hpp"
#include "engine/world.hpp"

namespace granbend::test {


struct Placed {
  ShapeSpec spec;
  double size;
  Vec2 position;
  double angle;
};

inline World place(const std::vector<Placed>& bodies, double overlap_limit = WorldParams{}.overlap_limit) {
  World w;
  w.cell.periodic = false;
  w.params.overlap_limit = overlap_limit;
  for (const Placed& b : bodies) add_particle(w, find_or_add_shape(w, b.spec), b.size, b.position, b.angle);
  evaluate_contacts(w);
  return w;
}

/// Places the bodies one by one, each moved along the line from the centroid of those already
/// placed through its wanted position until its deepest overlap is `overlap` (of its size): a
/// touching cluster of any shapes, with shallow contacts.
inline World settle(std::vector<Placed> bodies, double overlap = 0.004) {
  std::vector<Placed> placed;
  for (const Placed& b : bodies) {
    if (placed.empty()) {
      placed.push_back(b);
      continue;
    }
    Vec2 centre = Vec2::Zero();
    for (const Placed& q : placed) centre += q.position;
    centre /= static_cast<double>(placed.size());
    Vec2 u = b.position - centre;
    u = u.norm() > 1e-9 ? Vec2(u.normalized()) : Vec2(1.0, 0.0);
    const double target = overlap * b.size;
    // f(t) = deepest overlap of the body at b.position + t u with the others, minus the target
    // (-target without contact); decreasing in t.
    auto f = [&](double t) {
      std::vector<Placed> trial = placed;
      trial.push_back(b);
      trial.back().position = b.position + t * u;
      const World w = place(trial, 100.0);
      const auto last = static_cast<std::uint32_t>(trial.size() - 1);
      double deepest = 0.0;
      for (const Contact& c : w.contacts) {
        if (c.i == last || c.j == last) deepest = std::max(deepest, c.overlap);
      }
      return deepest - target;
    };
    const double step = 0.1 * b.size;
    double lo = 0.0, hi = 0.0;  // f(lo) > 0 >= f(hi)
    if (f(0.0) > 0.0) {
      for (int k = 1; k <= 100 && f(hi = k * step) > 0.0; ++k) lo = hi;
    } else {
      for (int k = 1; k <= 100 && f(lo = -k * step) <= 0.0; ++k) hi = lo;
    }
    for (int k = 0; k < 40; ++k) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) > 0.0 ? lo : hi) = mid;
    }
    placed.push_back(b);
    placed.back().position = b.position + hi * u;
  }
  return place(placed);
}

/// Seven circles: one in the middle, six around it, touching it with a small overlap.
inline World circle_cluster() {
  const ShapeSpec disk{};
  const double sizes[7] = {1.2, 0.8, 1.0, 0.9, 1.1, 0.7, 1.0};
  std::vector<Placed> b{{disk, sizes[0], {0.0, 0.0}, 0.3}};
  for (int k = 0; k < 6; ++k) {
    const double a = kPi / 3.0 * k + 0.2;
    const double d = 0.5 * (sizes[0] + sizes[k + 1]) * 0.97;
    b.push_back({disk, sizes[k + 1], {d * std::cos(a), d * std::sin(a)}, 0.7 * k});
  }
  return place(b);
}

/// Ovals (aspect ratio 1.6) on a 3 x 3 grid at various angles, several touching.
inline World oval_cluster() {
  ShapeSpec oval;
  oval.kind = ShapeKind::Oval;
  oval.oval.aspect_ratio = 1.6;
  std::vector<Placed> b;
  const double angles[9] = {0.0, 1.5708, 0.4, 1.2, 0.0, 2.6, 0.9, 1.5708, 0.2};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      b.push_back({oval, 1.0, {1.1 * c + 0.12 * r, 1.0 * r}, angles[3 * r + c]});
    }
  }
  return settle(b);
}

/// Nobbies (5 satellites) interlocking on a small grid.
inline World nobby_cluster() {
  ShapeSpec nobby;
  nobby.kind = ShapeKind::Nobby;
  std::vector<Placed> b;
  const double angles[6] = {0.0, 0.6, 0.3, 1.1, 0.9, 0.2};
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      b.push_back({nobby, 1.0, {1.1 * c + 0.5 * r, 0.95 * r}, angles[3 * r + c]});
    }
  }
  return settle(b);
}

/// Two equal circles touching along x (one contact), the left one turned by 0.5 rad.
inline World two_circles() {
  const ShapeSpec disk{};
  return place({{disk, 1.0, {0.0, 0.0}, 0.5}, {disk, 1.0, {0.99, 0.0}, 0.0}});
}

/// A small packing made flexible, relaxed, with an RVE, before and after a bending probe.
struct BendingCase {
  World periodic;            // the isotropic periodic packing
  World before;              // flexible, relaxed, RVE defined on it
  World after;               // after the bending probe
  FlexibleBoundary boundary;
  Rve rve;
  Configuration reference;   // of `before`
  ProbeResult probe;
};

inline const BendingCase& bending_case() {
  static const BendingCase c = [] {
    BendingCase b;
    PackingParams pp;
    pp.count = 60;
    pp.seed = 3;
    pp.relax.force_ratio = 1e-3;
    b.periodic = make_isotropic_packing(pp, WorldParams{});
    b.before = b.periodic;
    b.boundary = convert_to_flexible(b.before, pp.pressure);
    RelaxCriterion crit;
    crit.force_ratio = crit.moment_ratio = 1e-4;
    relax_flexible(b.before, b.boundary, crit);
    b.rve = define_rve(b.before, b.boundary);
    b.reference = snapshot_configuration(b.before);
    b.after = b.before;
    FlexibleBoundary boundary = b.boundary;
    ProbeParams prm;
    prm.relax = crit;
    b.probe = run_probe(b.after, boundary, b.rve, ProbeKind::Bending, prm);
    return b;
  }();
  return c;
}

// ---- the bending case frozen in tests/snapshots/bending_case/ -----------------------------------
// The reference images are drawn from saved states, so that they depend on the rendering code
// only, not on how the engine packs, converts, relaxes and probes today (it keeps improving).
// GRANBEND_UPDATE_SNAPSHOTS=1 rebuilds the case with the engine and saves it again, with the
// images. The content tests use the live bending_case().

namespace detail {

inline void write_ids(std::ostream& out, const char* name, const std::vector<std::uint32_t>& v) {
  out << name << ' ' << v.size();
  for (std::uint32_t k : v) out << ' ' << k;
  out << '\n';
}

inline std::vector<std::uint32_t> read_ids(std::istream& in, const char* name) {
  std::string key;
  std::size_t n = 0;
  if (!(in >> key >> n) || key != name) throw std::runtime_error(std::string("bending case: expected ") + name);
  std::vector<std::uint32_t> v(n);
  for (std::uint32_t& k : v) in >> k;
  return v;
}

inline double read_value(std::istream& in, const char* name) {
  std::string key;
  double v = 0.0;
  if (!(in >> key >> v) || key != name) throw std::runtime_error(std::string("bending case: expected ") + name);
  return v;
}

inline std::string serialize_case(const BendingCase& c) {
  std::ostringstream out;
  out.precision(17);
  out << "granbend-render-bending-case 1\n";
  out << "pressure " << c.boundary.pressure << '\n';
  write_ids(out, "chain", c.boundary.chain);
  write_ids(out, "bottom", c.boundary.bottom);
  write_ids(out, "right", c.boundary.right);
  write_ids(out, "top", c.boundary.top);
  write_ids(out, "left", c.boundary.left);
  std::vector<std::uint32_t> members;
  for (std::size_t k = 0; k < c.rve.member.size(); ++k) members.push_back(c.rve.member[k] ? 1u : 0u);
  write_ids(out, "member", members);
  write_ids(out, "peripheral", c.rve.peripheral);
  write_ids(out, "interior", c.rve.interior);
  write_ids(out, "rattlers", c.rve.rattlers);
  out << "origin_x " << c.rve.origin.x() << "\norigin_y " << c.rve.origin.y() << '\n';
  out << "area_0 " << c.rve.area[0] << "\narea_1 " << c.rve.area[1] << '\n';
  out << "i22_0 " << c.rve.i22[0] << "\ni22_1 " << c.rve.i22[1] << '\n';
  out << "d_eps " << c.probe.d_eps << "\nd_psi " << c.probe.d_psi << '\n';
  return out.str();
}

inline void deserialize_case(const std::string& text, BendingCase& c) {
  std::istringstream in(text);
  std::string magic;
  int version = 0;
  if (!(in >> magic >> version) || magic != "granbend-render-bending-case" || version != 1) {
    throw std::runtime_error("bending case: not a granbend-render-bending-case 1 file");
  }
  c.boundary.pressure = read_value(in, "pressure");
  c.boundary.chain = read_ids(in, "chain");
  c.boundary.bottom = read_ids(in, "bottom");
  c.boundary.right = read_ids(in, "right");
  c.boundary.top = read_ids(in, "top");
  c.boundary.left = read_ids(in, "left");
  const std::vector<std::uint32_t> members = read_ids(in, "member");
  c.rve.member.assign(members.size(), false);
  for (std::size_t k = 0; k < members.size(); ++k) c.rve.member[k] = members[k] != 0;
  c.rve.peripheral = read_ids(in, "peripheral");
  c.rve.interior = read_ids(in, "interior");
  c.rve.rattlers = read_ids(in, "rattlers");
  const double ox = read_value(in, "origin_x"), oy = read_value(in, "origin_y");
  c.rve.origin = {ox, oy};
  c.rve.area[0] = read_value(in, "area_0");
  c.rve.area[1] = read_value(in, "area_1");
  c.rve.i22[0] = read_value(in, "i22_0");
  c.rve.i22[1] = read_value(in, "i22_1");
  c.probe.kind = ProbeKind::Bending;
  c.probe.d_eps = read_value(in, "d_eps");
  c.probe.d_psi = read_value(in, "d_psi");
}

}  // namespace detail

/// The bending case as saved in `directory` (periodic.state, before.state, after.state,
/// case.txt); with GRANBEND_UPDATE_SNAPSHOTS=1, bending_case() saved there first. Throws with the
/// regeneration command if the files are missing or unreadable.
inline const BendingCase& frozen_bending_case(const std::filesystem::path& directory) {
  static const BendingCase c = [&] {
    const char* update = std::getenv("GRANBEND_UPDATE_SNAPSHOTS");
    if (update != nullptr && std::string(update) == "1") {
      const BendingCase& live = bending_case();
      std::filesystem::create_directories(directory);
      save_state(live.periodic, (directory / "periodic.state").string());
      save_state(live.before, (directory / "before.state").string());
      save_state(live.after, (directory / "after.state").string());
      const std::filesystem::path tmp = directory / "case.txt.tmp";
      {
        std::ofstream out(tmp);
        out << detail::serialize_case(live);
      }
      std::filesystem::rename(tmp, directory / "case.txt");
      std::printf("saved the bending case in %s\n", directory.c_str());
    }
    BendingCase b;
    try {
      b.periodic = load_state((directory / "periodic.state").string());
      b.before = load_state((directory / "before.state").string());
      b.after = load_state((directory / "after.state").string());
      std::ifstream in(directory / "case.txt");
      if (!in) throw std::runtime_error("missing " + (directory / "case.txt").string());
      std::stringstream text;
      text << in.rdbuf();
      detail::deserialize_case(text.str(), b);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("the frozen bending case in ") + directory.string() +
                               " cannot be read (" + e.what() +
                               "); rebuild it and the images with GRANBEND_UPDATE_SNAPSHOTS=1, then look at them");
    }
    // The contacts of the saved positions (the state files keep pairs and springs, not contacts).
    for (World* w : {&b.periodic, &b.before, &b.after}) evaluate_contacts(*w);
    b.reference = snapshot_configuration(b.before);
    if (b.rve.member.size() != b.after.particles.count()) throw std::runtime_error("bending case: RVE and state disagree");
    return b;
  }();
  return c;
}

}  // namespace granbend::test
