#pragma once
// The closed chain of peripheral particles of a set of particles: the outer
// face of their contact network (centres as vertices, contacts as edges),
// walked counter-clockwise. The paper's flexible boundary and the RVE's
// peripheral particles are both such chains.
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

// Contacts between members of `in_set` (by particle index), as an undirected
// adjacency list with neighbours sorted by index (deterministic).
std::vector<std::vector<std::uint32_t>> contact_graph(const World& world, const std::vector<bool>& in_set);

// CCW outer chain of the largest connected component of the members.
// Walks the outer face (exterior on the right); where the walk visits a
// particle twice (a cut vertex: dangling branches, blocks joined at one
// particle) it is split into simple cycles and the one enclosing the largest
// area is kept, so the result is a simple closed polygon of centres. Empty if
// fewer than three members touch.
std::vector<std::uint32_t> outer_chain(const World& world, const std::vector<std::vector<std::uint32_t>>& graph,
                                       const std::vector<bool>& in_set);

// Signed area of the polygon through the given points (CCW positive).
double polygon_area(const std::vector<Vec2>& points);
// Area centroid and second moments about it, integral of x^2, y^2 (x1, x2).
struct PolygonMoments {
  double area = 0.0;
  Vec2 centroid = Vec2::Zero();
  double ixx = 0.0, iyy = 0.0;  // integral of (x - cx)^2 dA and (y - cy)^2 dA
};
PolygonMoments polygon_moments(const std::vector<Vec2>& points);
// Point-in-polygon (crossing number).
bool polygon_contains(const std::vector<Vec2>& points, const Vec2& p);

}  // namespace granbend
