#include "polygon.hpp"


namespace granbend {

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
