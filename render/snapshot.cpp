#include "render/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/flexible_boundary.hpp"
#include "engine/rve.hpp"
#include "engine/world.hpp"
#include "render/increment_field.hpp"

namespace granbend::render {

std::string_view to_string(Role role) {
  switch (role) {
    case Role::Interior: return "interior";
    case Role::Membrane: return "membrane";
    case Role::Side: return "side";
    case Role::RveInterior: return "RVE interior";
    case Role::RvePeripheral: return "RVE peripheral";
    case Role::Outside: return "outside RVE";
  }
  return "?";
}

namespace {

double signed_area(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t k = 0, n = p.size(); k < n; ++k) a += cross(p[k], p[(k + 1) % n]);
  return 0.5 * a;
}

bool in_triangle(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
  // Closed triangle (CCW): a vertex on an edge blocks the ear too.
  return cross(b - a, q - a) >= 0.0 && cross(c - b, q - b) >= 0.0 && cross(a - c, q - c) >= 0.0;
}

// Ear clipping of a simple polygon; the triangles come out CCW.
std::vector<std::uint32_t> triangulate(const std::vector<Vec2>& p) {
  std::vector<std::uint32_t> out;
  const std::size_t n = p.size();
  if (n < 3) return out;
  std::vector<std::uint32_t> ring(n);
  std::iota(ring.begin(), ring.end(), 0u);
  if (signed_area(p) < 0.0) std::reverse(ring.begin(), ring.end());
  out.reserve(3 * (n - 2));
  const double scale = 1e-12 * std::max(1.0, p.front().squaredNorm());
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    bool clipped = false;
    for (std::size_t k = 0; k < m && !clipped; ++k) {
      const std::uint32_t ia = ring[(k + m - 1) % m], ib = ring[k], ic = ring[(k + 1) % m];
      const Vec2 &a = p[ia], &b = p[ib], &c = p[ic];
      if (cross(b - a, c - b) <= scale) continue;  // reflex or flat: not an ear
      bool blocked = false;
      for (std::uint32_t q : ring) {
        if (q == ia || q == ib || q == ic) continue;
        if (p[q] == a || p[q] == b || p[q] == c) continue;
        if (in_triangle(p[q], a, b, c)) {
          blocked = true;
          break;
        }
      }
      if (blocked) continue;
      out.insert(out.end(), {ia, ib, ic});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) {  // degenerate remainder (round-off): cut a fan-like corner and go on
      out.insert(out.end(), {ring[m - 1], ring[0], ring[1]});
      ring.erase(ring.begin());
    }
  }
  out.insert(out.end(), {ring[0], ring[1], ring[2]});
  return out;
}

// Distance from the origin to the outline along +x (the nearest crossing).
double x_reach(const std::vector<Vec2>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0, n = p.size(); k < n; ++k) {
    const Vec2& a = p[k];
    const Vec2& b = p[(k + 1) % n];
    if ((a.y() > 0.0) == (b.y() > 0.0)) continue;  // does not cross y = 0
    const double t = a.y() / (a.y() - b.y());
    const double x = a.x() + t * (b.x() - a.x());
    if (x > 0.0) best = std::min(best, x);
  }
  if (!std::isfinite(best)) {
    best = 0.0;
    for (const Vec2& q : p) best = std::max(best, q.norm());
  }
  return best;
}

void grow(Box& box, const Vec2& q, bool& first) {
  if (first) {
    box = {q.x(), q.y(), q.x(), q.y()};
    first = false;
    return;
  }
  box.x0 = std::min(box.x0, q.x());
  box.y0 = std::min(box.y0, q.y());
  box.x1 = std::max(box.x1, q.x());
  box.y1 = std::max(box.y1, q.y());
}

}  // namespace

OutlineTemplate make_outline_template(const ShapeTemplate& shape, double points_per_radian) {
  OutlineTemplate t;
  t.kind = shape.kind;
  t.polygon = outline_polygon(shape, points_per_radian);
  if (signed_area(t.polygon) < 0.0) std::reverse(t.polygon.begin(), t.polygon.end());
  t.triangles = triangulate(t.polygon);
  t.x_reach = x_reach(t.polygon);
  return t;
}

double outline_points_per_radian_for(const World& world, int frame_pixels) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  if (n == 0 || frame_pixels <= 0) return 8.0;
  double mean = 0.0, x0 = p.x[0], x1 = p.x[0], y0 = p.y[0], y1 = p.y[0];
  for (std::size_t k = 0; k < n; ++k) {
    mean += p.size[k];
    x0 = std::min(x0, p.x[k]);
    x1 = std::max(x1, p.x[k]);
    y0 = std::min(y0, p.y[k]);
    y1 = std::max(y1, p.y[k]);
  }
  mean /= static_cast<double>(n);
  double extent = std::max(x1 - x0, y1 - y0) + 2.0 * mean;
  if (world.cell.periodic) extent = std::max(extent, std::max(world.cell.lx, world.cell.ly));
  const double pixels_per_unit = 0.8 * frame_pixels / extent;  // the keys and the text take the rest
  const double radius_px = 0.5 * mean * pixels_per_unit;
  // A chord spanning the angle t of a circle of radius r misses the arc by the sagitta
  // r (1 - cos(t/2)) ~ r t^2 / 8; at most kSagittaPx pixels means t = sqrt(8 kSagittaPx / r), i.e.
  // 1 / t points per radian. Small particles need few points, and each point costs llvmpipe a
  // triangle of the fill and a segment of the edge (the frame time is per primitive).
  constexpr double kSagittaPx = 0.35;
  return std::clamp(std::sqrt(radius_px / (8.0 * kSagittaPx)), kMinPointsPerRadian, 8.0);
}

Snapshot make_snapshot(const World& world, const FlexibleBoundary* boundary, const Rve* rve,
                       const Configuration* reference, SnapshotText text, double outline_points_per_radian) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  if (reference != nullptr && (reference->x.size() != n || reference->y.size() != n || reference->theta.size() != n)) {
    throw std::invalid_argument("make_snapshot: the reference configuration has " + std::to_string(reference->x.size()) +
                                " particles, the world " + std::to_string(n));
  }
  if (rve != nullptr && rve->member.size() != n) {
    throw std::invalid_argument("make_snapshot: the RVE was defined on " + std::to_string(rve->member.size()) +
                                " particles, the world has " + std::to_string(n));
  }

  Snapshot s;
  s.templates.reserve(world.shapes.size());
  for (const ShapeTemplate& shape : world.shapes) {
    s.templates.push_back(make_outline_template(shape, outline_points_per_radian));
  }

  // Roles.
  std::vector<Role> roles(n, Role::Interior);
  if (boundary != nullptr) {
    const std::vector<ParticleRole> engine_roles = particle_roles(world, *boundary);
    for (std::size_t k = 0; k < n; ++k) {
      switch (engine_roles[k]) {
        case ParticleRole::Interior: roles[k] = Role::Interior; break;
        case ParticleRole::Membrane: roles[k] = Role::Membrane; break;
        case ParticleRole::Side: roles[k] = Role::Side; break;
      }
    }
  }
  if (rve != nullptr) {
    for (std::size_t k = 0; k < n; ++k) {
      if (rve->member[k]) {
        roles[k] = Role::RveInterior;
      } else if (roles[k] == Role::Interior) {
        roles[k] = Role::Outside;
      }
    }
    for (std::uint32_t k : rve->peripheral) roles[k] = Role::RvePeripheral;
  }

  // Per-particle contact measures.
  std::vector<int> coordination(n, 0);
  std::vector<double> mobilised(n, 0.0);
  const double mu = world.params.law.mu;
  for (const Contact& c : world.contacts) {
    ++coordination[c.i];
    ++coordination[c.j];
    const double m = (mu > 0.0 && c.fn > 0.0) ? std::min(1.0, std::abs(c.ft) / (mu * c.fn)) : 0.0;
    mobilised[c.i] = std::max(mobilised[c.i], m);
    mobilised[c.j] = std::max(mobilised[c.j], m);
  }

  // Particles and their outlines.
  std::size_t total_points = 0;
  for (std::size_t k = 0; k < n; ++k) total_points += s.templates[p.shape[k]].polygon.size();
  s.outline_points.reserve(total_points);
  s.particles.reserve(n);
  Box bounds;
  bool first = true;
  double size_sum = 0.0;
  const bool periodic = world.cell.periodic;
  for (std::size_t k = 0; k < n; ++k) {
    SnapshotParticle q;
    q.id = static_cast<std::uint32_t>(k);
    q.shape = p.shape[k];
    const OutlineTemplate& t = s.templates[q.shape];
    q.kind = t.kind;
    q.size = p.size[k];
    q.position = {p.x[k], p.y[k]};
    q.angle = p.theta[k];
    q.velocity = {p.vx[k], p.vy[k]};
    q.spin = p.w[k];
    q.role = roles[k];
    if (reference != nullptr) {
      q.rotation = p.theta[k] - reference->theta[k];
      const Vec2 d = displacement_between(reference->x[k], reference->y[k], p.x[k], p.y[k], &world.cell);
      q.displacement = std::hypot(d.x(), d.y());
    }
    q.coordination = coordination[k];
    q.mobilised_friction = mobilised[k];
    q.outline_begin = static_cast<std::uint32_t>(s.outline_points.size());
    q.outline_count = static_cast<std::uint32_t>(t.polygon.size());
    const double cs = std::cos(q.angle) * q.size, sn = std::sin(q.angle) * q.size;
    for (const Vec2& u : t.polygon) {
      const Vec2 w(q.position.x() + cs * u.x() - sn * u.y(), q.position.y() + sn * u.x() + cs * u.y());
      s.outline_points.push_back(w);
      grow(bounds, w, first);
    }
    size_sum += q.size;
    s.particles.push_back(q);
  }
  s.mean_size = n > 0 ? size_sum / static_cast<double>(n) : 0.0;

  // Contacts.
  s.contacts.reserve(world.contacts.size());
  double fn_sum = 0.0;
  std::size_t fn_count = 0;
  for (const Contact& c : world.contacts) {
    SnapshotContact q;
    q.i = c.i;
    q.j = c.j;
    q.a = {p.x[c.i], p.y[c.i]};
    q.b = q.a + c.branch;
    q.point = c.point;
    q.normal = c.normal;
    q.fn = c.fn;
    q.ft = c.ft;
    // Without friction every contact is at its Coulomb limit of zero; "sliding" means the
    // frictional limit mu fn > 0 is reached, which is what the picture and the VTK files mark.
    q.sliding = c.sliding && world.params.law.mu > 0.0 && c.fn > 0.0;
    q.via_point = s.templates[p.shape[c.i]].kind == ShapeKind::Nobby || s.templates[p.shape[c.j]].kind == ShapeKind::Nobby;
    // j's image is x_j + shift L (engine collide), so j itself is at the image - shift L.
    if (c.shift_x != 0 || c.shift_y != 0) q.image_offset = -Vec2(c.shift_x * world.cell.lx, c.shift_y * world.cell.ly);
    if (c.fn > 0.0) {
      fn_sum += c.fn;
      ++fn_count;
    }
    s.max_fn = std::max(s.max_fn, c.fn);
    s.contacts.push_back(q);
  }
  s.mean_fn = fn_count > 0 ? fn_sum / static_cast<double>(fn_count) : 0.0;

  // Boundaries.
  if (boundary != nullptr) {
    s.has_flexible_boundary = true;
    s.flexible_chain.reserve(boundary->chain.size());
    for (std::uint32_t k : boundary->chain) s.flexible_chain.emplace_back(p.x[k], p.y[k]);
  }
  if (rve != nullptr) {
    s.has_rve = true;
    for (const Vec2& v : rve_polygon(world, *rve, RveBoundary::ThroughCenters)) s.rve_through_centres.push_back(v + rve->origin);
    for (const Vec2& v : rve_polygon(world, *rve, RveBoundary::Encompassing)) s.rve_encompassing.push_back(v + rve->origin);
  }
  s.has_reference = reference != nullptr;
  s.periodic = periodic;
  if (periodic) {
    s.cell = {0.0, 0.0, world.cell.lx, world.cell.ly};
    grow(bounds, {0.0, 0.0}, first);
    grow(bounds, {world.cell.lx, world.cell.ly}, first);
  }
  s.bounds = bounds;

  s.friction = mu;
  s.time = world.time;
  s.step = world.step_count;
  s.text = std::move(text);
  if (!s.text.step) s.text.step = world.step_count;
  return s;
}

}  // namespace granbend::render
