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
  // The largest connected component of the members: a pair of rattlers
  // touching each other is no boundary.
  const std::size_t n = p.count();
  std::vector<std::int64_t> component(n, -1);
  std::int64_t best_component = -1;
  std::size_t best_size = 0;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!in_set[k] || component[k] >= 0 || graph[k].empty()) continue;
    std::vector<std::uint32_t> stack{k};
    component[k] = k;
    std::size_t size = 0;
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      ++size;
      for (std::uint32_t w : graph[v])
        if (component[w] < 0) {
          component[w] = k;
          stack.push_back(w);
        }
    }
    if (size > best_size) {
      best_size = size;
      best_component = k;
    }
  }
  if (best_component < 0) return {};
  // Start at its lowest vertex (then leftmost): always on the outer face.
  std::int64_t start = -1;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (component[k] != best_component) continue;
    if (start < 0 || p.y[k] < p.y[start] || (p.y[k] == p.y[start] && p.x[k] < p.x[start])) start = k;
  }
  // Walk the outer face counter-clockwise (exterior on the right): arriving
  // at v, leave by the neighbour at the smallest counter-clockwise angle from
  // the direction back to where we came from. From the lowest vertex we
  // pretend to have come from straight below.
  std::vector<std::uint32_t> walk;
  const auto s = static_cast<std::uint32_t>(start);
  double in_angle = -kPi / 2.0;
  std::uint32_t v = s;
  std::int64_t prev = -1, first_next = -1;
  const std::size_t limit = 4 * n + 8;
  for (std::size_t guard = 0; guard < limit; ++guard) {
    std::int64_t best = -1;
    double best_turn = 1e9;
    for (std::uint32_t w : graph[v]) {
      const Vec2 d = pos(w) - pos(v);
      double turn = std::atan2(d.y(), d.x()) - in_angle;
      while (turn <= 1e-12) turn += 2.0 * kPi;
      while (turn > 2.0 * kPi + 1e-12) turn -= 2.0 * kPi;
      if (static_cast<std::int64_t>(w) == prev && graph[v].size() > 1) turn = 2.0 * kPi + 1.0;  // back only at a dead end
      if (turn < best_turn) {
        best_turn = turn;
        best = w;
      }
    }
    if (best < 0) break;
    // Done when the first edge of the walk comes round again.
    if (v == s && first_next >= 0 && best == first_next) break;
    if (first_next < 0) first_next = best;
    walk.push_back(v);
    const Vec2 back = pos(v) - pos(static_cast<std::uint32_t>(best));
    in_angle = std::atan2(back.y(), back.x());
    prev = v;
    v = static_cast<std::uint32_t>(best);
  }
  // The walk is a closed sequence; a vertex visited twice is a cut vertex.
  // Split it there into simple cycles (a dangling branch gives cycles with no
  // area) and keep the cycle enclosing the largest area.
  std::vector<std::vector<std::uint32_t>> cycles;
  std::vector<std::uint32_t> stack;
  std::map<std::uint32_t, std::size_t> where;
  for (std::uint32_t k : walk) {
    auto it = where.find(k);
    if (it != where.end()) {
      std::vector<std::uint32_t> loop(stack.begin() + static_cast<std::ptrdiff_t>(it->second), stack.end());
      for (std::size_t m = it->second + 1; m < stack.size(); ++m) where.erase(stack[m]);
      stack.resize(it->second + 1);
      cycles.push_back(std::move(loop));
      continue;
    }
    where[k] = stack.size();
    stack.push_back(k);
  }
  cycles.push_back(stack);
  std::vector<std::uint32_t> chain;
  double best_area = 0.0;
  for (const auto& cyc : cycles) {
    if (cyc.size() < 3) continue;
    std::vector<Vec2> poly;
    for (std::uint32_t k : cyc) poly.push_back(pos(k));
    const double a = std::abs(polygon_area(poly));
    if (a > best_area) {
      best_area = a;
      chain = cyc;
    }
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
