#pragma once
// Polygons through particle centres (the flexible boundary's ring, the RVE's
// boundaries): area, moments and containment.
#include <cstdint>
#include <vector>

#include "vec2.hpp"

namespace granbend {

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
