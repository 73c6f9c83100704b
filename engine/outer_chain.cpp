#include "outer_chain.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace granbend {

std::vector<std::vector<std::uint32_t>> contact_graph(const World& world, const std::vector<bool>& in_set) {
  std::vector<std::vector<std::uint32_t>> g(world.particles.count());
  for (const Contact& c : world.contacts) {
    if (!in_set[c.i] || !in_set[c.j] || c.shift_x != 0 || c.shift_y != 0) continue;
    g[c.i].push_back(c.j);
    g[c.j].push_back(c.i);
  }
  for (auto& n : g) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());  // nobbies touch at several points
  }
  return g;
}

std::vector<std::uint32_t> outer_chain(const World& world, const std::vector<std::vector<std::uint32_t>>& graph,
                                       const std::vector<bool>& in_set) {
  const Particles& p = world.particles;
  auto pos = [&](std::uint32_t k) { return Vec2(p.x[k], p.y[k]); };
  // Start at the lowest member that has at least two neighbours (then leftmost).
  std::int64_t start = -1;
  for (std::uint32_t k = 0; k < p.count(); ++k) {
    if (!in_set[k] || graph[k].size() < 2) continue;
    if (start < 0 || p.y[k] < p.y[start] || (p.y[k] == p.y[start] && p.x[k] < p.x[start])) start = k;
  }
  if (start < 0) return {};
  // Walk the outer face: arriving at v from u, leave by the neighbour that is
  // the first clockwise from the reversed edge v->u (the "rightmost" turn keeps
  // the face on the left, i.e. the walk CCW around the outside... as seen from
  // outside: the exterior stays on the right).
  std::vector<std::uint32_t> walk;
  const auto s = static_cast<std::uint32_t>(start);
  // From the lowest vertex, the incoming direction is "from below": pretend we
  // came from a point straight below it.
  double in_angle = -kPi / 2.0;  // direction from v back to the previous vertex
  std::uint32_t v = s;
  std::int64_t prev = -1;
  const std::size_t limit = 4 * p.count() + 8;
  for (std::size_t guard = 0; guard < limit; ++guard) {
    walk.push_back(v);
    // Candidate: smallest CCW angle from the back direction (turning right
    // as much as possible keeps the outside on the right when walking CCW).
    std::int64_t best = -1;
    double best_turn = 1e9;
    for (std::uint32_t w : graph[v]) {
      const Vec2 d = pos(w) - pos(v);
      double turn = std::atan2(d.y(), d.x()) - in_angle;  // CCW angle from back direction
      while (turn <= 1e-12) turn += 2.0 * kPi;
      while (turn > 2.0 * kPi + 1e-12) turn -= 2.0 * kPi;
      if (static_cast<std::int64_t>(w) == prev && graph[v].size() > 1) turn = 2.0 * kPi + 1.0;  // back only if dead end
      if (turn < best_turn) {
        best_turn = turn;
        best = w;
      }
    }
    if (best < 0) break;
    const Vec2 back = pos(v) - pos(static_cast<std::uint32_t>(best));
    in_angle = std::atan2(back.y(), back.x());
    prev = v;
    v = static_cast<std::uint32_t>(best);
    if (v == s && walk.size() > 2) break;
  }
  // Cut out excursions: whenever a vertex repeats, drop the loop between.
  std::vector<std::uint32_t> chain;
  std::map<std::uint32_t, std::size_t> where;
  for (std::uint32_t k : walk) {
    auto it = where.find(k);
    if (it != where.end()) {
      for (std::size_t m = it->second + 1; m < chain.size(); ++m) where.erase(chain[m]);
      chain.resize(it->second + 1);
      continue;
    }
    where[k] = chain.size();
    chain.push_back(k);
  }
  if (chain.size() < 3) return {};
  std::vector<Vec2> poly;
  for (std::uint32_t k : chain) poly.push_back(pos(k));
  if (polygon_area(poly) < 0.0) std::reverse(chain.begin(), chain.end());
  return chain;
}

double polygon_area(const std::vector<Vec2>& pts) {
  double a = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) a += cross(pts[k], pts[(k + 1) % pts.size()]);
  return 0.5 * a;  // shoelace formula
}

PolygonMoments polygon_moments(const std::vector<Vec2>& pts) {
  // Green's theorem over the edges (standard polygon moment formulas).
  PolygonMoments m;
  double a = 0.0, cx = 0.0, cy = 0.0, sxx = 0.0, syy = 0.0;
  const std::size_t n = pts.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& p = pts[k];
    const Vec2& q = pts[(k + 1) % n];
    const double c = cross(p, q);
    a += c;
    cx += (p.x() + q.x()) * c;
    cy += (p.y() + q.y()) * c;
    sxx += (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) * c;
    syy += (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) * c;
  }
  m.area = 0.5 * a;
  if (m.area == 0.0) return m;
  m.centroid = Vec2(cx, cy) / (6.0 * m.area);
  // About the origin, then the parallel-axis theorem.
  m.ixx = sxx / 12.0 - m.area * m.centroid.x() * m.centroid.x();
  m.iyy = syy / 12.0 - m.area * m.centroid.y() * m.centroid.y();
  return m;
}

bool polygon_contains(const std::vector<Vec2>& pts, const Vec2& p) {
  bool inside = false;
  for (std::size_t a = 0, b = pts.size() - 1; a < pts.size(); b = a++) {
    if ((pts[a].y() > p.y()) != (pts[b].y() > p.y()) &&
        p.x() < (pts[b].x() - pts[a].x()) * (p.y() - pts[a].y()) / (pts[b].y() - pts[a].y()) + pts[a].x())
      inside = !inside;
  }
  return inside;
}

}  // namespace granbend
