#include "outer_chain.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "polygon.hpp"

namespace granbend {

std::vector<std::vector<std::uint32_t>> proximity_graph(const World& world, double gap) {
  // Uniform grid of bins at least as wide as the largest reach (no periodic images: open space).
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  std::vector<std::vector<std::uint32_t>> g(n);
  if (n == 0) return g;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300, dmax = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    x0 = std::min(x0, p.x[k]);
    y0 = std::min(y0, p.y[k]);
    x1 = std::max(x1, p.x[k]);
    y1 = std::max(y1, p.y[k]);
    dmax = std::max(dmax, 2.0 * p.bound_radius[k]);
  }
  const double bin = dmax + gap;
  const auto nx = static_cast<std::size_t>(std::clamp(std::floor((x1 - x0) / bin) + 1.0, 1.0, 4.0 * static_cast<double>(n)));
  const auto ny = static_cast<std::size_t>(std::clamp(std::floor((y1 - y0) / bin) + 1.0, 1.0, 4.0 * static_cast<double>(n)));
  auto cell = [&](double v, double v0, std::size_t count) {
    return std::min(count - 1, static_cast<std::size_t>(std::max(0.0, (v - v0) / bin)));
  };
  std::vector<std::vector<std::uint32_t>> bins(nx * ny);
  for (std::uint32_t k = 0; k < n; ++k) bins[cell(p.y[k], y0, ny) * nx + cell(p.x[k], x0, nx)].push_back(k);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::size_t cx = cell(p.x[i], x0, nx), cy = cell(p.y[i], y0, ny);
    for (std::size_t by = cy == 0 ? 0 : cy - 1; by <= std::min(ny - 1, cy + 1); ++by)
      for (std::size_t bx = cx == 0 ? 0 : cx - 1; bx <= std::min(nx - 1, cx + 1); ++bx)
        for (std::uint32_t j : bins[by * nx + bx]) {
          if (j <= i) continue;
          const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
          if (d - (p.bound_radius[i] + p.bound_radius[j]) > gap) continue;  // bounding circles further apart than gap
          g[i].push_back(j);
          g[j].push_back(i);
        }
  }
  for (auto& nb : g) std::sort(nb.begin(), nb.end());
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

}  // namespace granbend
