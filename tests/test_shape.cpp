// Tests for engine/shape: templates at unit equivalent diameter, their mass properties
// (checked against closed forms and against brute-force integration of contains()),
// outline structure, and the angular helpers.
#include "engine/shape.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace granbend {
namespace {

constexpr double kUnitArea = kPi / 4.0;
constexpr double kDeg = kPi / 180.0;

Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

Vec2 arc_start_point(const ShapeTemplate& s, const OutlineArc& arc) {
  const OutlineCircle& c = s.circles[static_cast<std::size_t>(arc.circle)];
  return c.center + c.radius * unit(arc.start);
}
Vec2 arc_end_point(const ShapeTemplate& s, const OutlineArc& arc) {
  const OutlineCircle& c = s.circles[static_cast<std::size_t>(arc.circle)];
  return c.center + c.radius * unit(arc.start + arc.span);
}

// Brute-force moments of the region contains() accepts: n x n midpoint rule over the bounding box.
AreaProperties grid_properties(const ShapeTemplate& shape, int n = 2000) {
  const double half = 1.001 * shape.bounding_radius;
  const double h = 2.0 * half / n;
  double area = 0.0, sx = 0.0, sy = 0.0, ixx = 0.0, iyy = 0.0, ixy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = -half + (i + 0.5) * h;
    for (int j = 0; j < n; ++j) {
      const double y = -half + (j + 0.5) * h;
      if (!contains(shape, Vec2(x, y))) continue;
      area += 1.0;
      sx += x;
      sy += y;
      ixx += x * x;
      iyy += y * y;
      ixy += x * y;
    }
  }
  const double da = h * h;
  AreaProperties p;
  p.area = area * da;
  p.centroid = Vec2(sx, sy) * da / p.area;
  // Parallel-axis theorem to the centroid.
  p.ixx = ixx * da - p.area * p.centroid.x() * p.centroid.x();
  p.iyy = iyy * da - p.area * p.centroid.y() * p.centroid.y();
  p.ixy = ixy * da - p.area * p.centroid.x() * p.centroid.y();
  p.polar_moment = p.ixx + p.iyy;
  return p;
}

void expect_matches_grid(const ShapeTemplate& shape) {
  const AreaProperties exact = arc_region_properties(shape.circles, shape.arcs);
  const AreaProperties grid = grid_properties(shape);
  const double rel = 3e-4;
  EXPECT_NEAR(grid.area, exact.area, rel * exact.area);
  EXPECT_NEAR(grid.polar_moment, exact.polar_moment, rel * exact.polar_moment);
  EXPECT_NEAR(grid.ixx, exact.ixx, rel * exact.ixx);
  EXPECT_NEAR(grid.iyy, exact.iyy, rel * exact.iyy);
  EXPECT_NEAR(grid.ixy, exact.ixy, rel * exact.polar_moment);
  EXPECT_NEAR(exact.polar_moment, shape.polar_moment, 1e-14);
}

void expect_unit_area_centred(const ShapeTemplate& shape) {
  const AreaProperties p = arc_region_properties(shape.circles, shape.arcs);
  EXPECT_NEAR(shape.area, kUnitArea, 1e-12);
  EXPECT_NEAR(p.area, kUnitArea, 1e-12);
  EXPECT_NEAR(p.centroid.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.centroid.y(), 0.0, 1e-12);
}

void expect_closed_chain(const ShapeTemplate& shape) {
  const std::size_t n = shape.arcs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 end = arc_end_point(shape, shape.arcs[i]);
    const Vec2 next = arc_start_point(shape, shape.arcs[(i + 1) % n]);
    EXPECT_NEAR((end - next).norm(), 0.0, 1e-12) << "arc " << i;
  }
}

void expect_arcs_normalised(const ShapeTemplate& shape) {
  for (const OutlineArc& arc : shape.arcs) {
    EXPECT_GE(arc.start, 0.0);
    EXPECT_LT(arc.start, 2.0 * kPi);
    EXPECT_GT(arc.span, 0.0);
    EXPECT_LE(arc.span, 2.0 * kPi);
  }
}

// Shoelace formula.
double polygon_area(const std::vector<Vec2>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) a += cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * a;
}

// Even-odd crossing test of p against a polygon given as coordinate arrays, and the distance
// from p to its edges (plain doubles: this loop dominates the suite under sanitizers).
bool inside_polygon(const std::vector<double>& xs, const std::vector<double>& ys, double px, double py,
                    double& distance) {
  bool inside = false;
  double best = 1e300;
  for (std::size_t i = 0, j = xs.size() - 1; i < xs.size(); j = i++) {
    const double ax = xs[j], ay = ys[j], bx = xs[i], by = ys[i];
    if ((ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay)) inside = !inside;
    const double ex = bx - ax, ey = by - ay;
    const double t = std::clamp(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    const double dx = px - ax - t * ex, dy = py - ay - t * ey;
    best = std::min(best, dx * dx + dy * dy);
  }
  distance = std::sqrt(best);
  return inside;
}

// contains() agrees with the arcs' outline on a grid, away from the boundary.
void expect_contains_matches_outline(const ShapeTemplate& shape) {
  std::vector<double> xs, ys;
  for (const Vec2& v : outline_polygon(shape, 100.0)) {
    xs.push_back(v.x());
    ys.push_back(v.y());
  }
  const int n = 51;
  const double half = 1.05 * shape.bounding_radius;
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Vec2 p(-half + 2.0 * half * (i + 0.5) / n, -half + 2.0 * half * (j + 0.5) / n);
      double distance = 0.0;
      const bool in_poly = inside_polygon(xs, ys, p.x(), p.y(), distance);
      if (distance < 1e-4) continue;  // chord sagitta at 100 points per radian is < 3e-5
      ++checked;
      EXPECT_EQ(contains(shape, p), in_poly) << "p = (" << p.x() << ", " << p.y() << ")";
    }
  }
  EXPECT_GT(checked, n * n / 2);
}

template <typename F>
void expect_invalid(F make, const std::string& word) {
  try {
    make();
    ADD_FAILURE() << "expected std::invalid_argument mentioning " << word;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
  }
}

// Independent four-arc oval geometry at b = 1, scaled to unit area with the closed-form area
// A = (pi - 2 phi) r2^2 + 2 phi r1^2 - 2 (a - r1)(r2 - b) (sectors plus the Green's-theorem
// chord terms).
struct OvalGeometry {
  double a, b, r1, r2;
};
OvalGeometry expected_oval(const OvalParams& p) {
  const double b = 1.0, a = p.aspect_ratio * b, r1 = p.end_radius_factor * b * b / a;
  const double r2 = ((a - r1) * (a - r1) + b * b - r1 * r1) / (2.0 * (b - r1));
  const double phi = std::atan2(r2 - b, a - r1);
  const double area = (kPi - 2.0 * phi) * r2 * r2 + 2.0 * phi * r1 * r1 - 2.0 * (a - r1) * (r2 - b);
  const double s = std::sqrt(kUnitArea / area);
  return {s * a, s * b, s * r1, s * r2};
}

// Independent nobby scale: union area = pi R^2 + n (pi rho^2 - lens(R, rho, d)), R = 1.
double expected_nobby_scale(const NobbyParams& p) {
  const double r = 1.0, rho = p.satellite_radius_ratio, d = p.satellite_distance_ratio;
  const double lens = r * r * std::acos((d * d + r * r - rho * rho) / (2.0 * d * r)) +
                      rho * rho * std::acos((d * d + rho * rho - r * r) / (2.0 * d * rho)) -
                      0.5 * std::sqrt((-d + r + rho) * (d + r - rho) * (d - r + rho) * (d + r + rho));
  const double area = kPi * r * r + p.satellites * (kPi * rho * rho - lens);
  return std::sqrt(kUnitArea / area);
}

const std::vector<OvalParams> kOvalCases = {{1.3, 1.0}, {1.3, 0.6}, {1.8, 1.0}, {2.5, 2.0}};
const std::vector<NobbyParams> kNobbyCases = {{5, 0.5, 1.0}, {3, 0.6, 0.9}, {6, 0.3, 1.1}, {2, 0.5, 0.8}};
// The brute-force comparisons run on the defaults and two other sets (they dominate run time).
const std::vector<OvalParams> kOvalGridCases = {{1.3, 1.0}, {1.3, 0.6}, {2.5, 2.0}};
const std::vector<NobbyParams> kNobbyGridCases = {{5, 0.5, 1.0}, {3, 0.6, 0.9}, {2, 0.5, 0.8}};

TEST(ShapeKindTest, NamesRoundTrip) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    ShapeKind parsed = kind == ShapeKind::Circle ? ShapeKind::Nobby : ShapeKind::Circle;
    ASSERT_TRUE(parse_shape_kind(to_string(kind), parsed));
    EXPECT_EQ(parsed, kind);
  }
  EXPECT_EQ(to_string(ShapeKind::Oval), "oval");
  ShapeKind out = ShapeKind::Oval;
  EXPECT_FALSE(parse_shape_kind("square", out));
  EXPECT_FALSE(parse_shape_kind("Circle", out));
  EXPECT_EQ(out, ShapeKind::Oval);
}

TEST(ArcDirectionTest, WrapsAroundZero) {
  const OutlineArc arc{0, 350.0 * kDeg, 20.0 * kDeg};
  EXPECT_TRUE(arc_contains_direction(arc, 5.0 * kDeg));
  EXPECT_TRUE(arc_contains_direction(arc, -5.0 * kDeg));
  EXPECT_TRUE(arc_contains_direction(arc, 355.0 * kDeg + 4.0 * kPi));
  EXPECT_FALSE(arc_contains_direction(arc, 15.0 * kDeg));
  EXPECT_FALSE(arc_contains_direction(arc, 340.0 * kDeg));
  EXPECT_TRUE(arc_contains_direction(arc, 15.0 * kDeg, 6.0 * kDeg));
  EXPECT_TRUE(arc_contains_direction(arc, 345.0 * kDeg, 6.0 * kDeg));
}

TEST(ArcDirectionTest, FullCircleContainsEverything) {
  const OutlineArc full{0, 1.0, 2.0 * kPi};
  for (double a = -7.0; a < 7.0; a += 0.37) EXPECT_TRUE(arc_contains_direction(full, a));
}

TEST(ArcRegionTest, OffsetCircleUsesParallelAxis) {
  const double r = 0.7;
  const std::vector<OutlineCircle> circles = {{Vec2(0.3, -0.2), r, 0}};
  const AreaProperties p = arc_region_properties(circles, {{0, 1.0, 2.0 * kPi}});
  EXPECT_NEAR(p.area, kPi * r * r, 1e-14);
  EXPECT_NEAR(p.centroid.x(), 0.3, 1e-14);
  EXPECT_NEAR(p.centroid.y(), -0.2, 1e-14);
  EXPECT_NEAR(p.ixx, kPi * std::pow(r, 4) / 4.0, 1e-14);
  EXPECT_NEAR(p.iyy, kPi * std::pow(r, 4) / 4.0, 1e-14);
  EXPECT_NEAR(p.ixy, 0.0, 1e-14);
  EXPECT_NEAR(p.polar_moment, kPi * std::pow(r, 4) / 2.0, 1e-14);
}

TEST(ArcRegionTest, LensOfTwoUnitCircles) {
  // Unit circles centred at (-+1/2, 0) meet at directions +-60 deg from the left centre.
  const std::vector<OutlineCircle> circles = {{Vec2(-0.5, 0.0), 1.0, 0}, {Vec2(0.5, 0.0), 1.0, 0}};
  const std::vector<OutlineArc> arcs = {{0, wrap_angle(-kPi / 3.0), 2.0 * kPi / 3.0},
                                        {1, 2.0 * kPi / 3.0, 2.0 * kPi / 3.0}};
  const AreaProperties p = arc_region_properties(circles, arcs);
  EXPECT_NEAR(p.area, 2.0 * kPi / 3.0 - std::sqrt(3.0) / 2.0, 1e-14);
  EXPECT_NEAR(p.centroid.norm(), 0.0, 1e-14);
  EXPECT_GT(p.iyy, p.ixx);  // the lens is tall and thin
}

TEST(CircleTest, UnitEquivalentDiameter) {
  const ShapeTemplate c = make_circle();
  EXPECT_EQ(c.kind, ShapeKind::Circle);
  ASSERT_EQ(c.circles.size(), 1u);
  ASSERT_EQ(c.arcs.size(), 1u);
  EXPECT_NEAR(c.circles[0].radius, 0.5, 1e-15);
  EXPECT_EQ(c.circles[0].history_group, 0);
  EXPECT_EQ(c.history_groups, 1);
  EXPECT_NEAR(c.arcs[0].span, 2.0 * kPi, 1e-15);
  EXPECT_NEAR(c.area, kUnitArea, 1e-14);
  EXPECT_NEAR(c.polar_moment, kPi / 32.0, 1e-14);  // pi D^4 / 32
  EXPECT_NEAR(c.bounding_radius, 0.5, 1e-14);
  EXPECT_TRUE(contains(c, Vec2(0.0, 0.5 - 1e-9)));
  EXPECT_FALSE(contains(c, Vec2(0.36, 0.36)));
}

TEST(OvalTest, UnitAreaCentred) {
  for (const OvalParams& p : kOvalCases) {
    SCOPED_TRACE(p.aspect_ratio);
    const ShapeTemplate s = make_oval(p);
    EXPECT_EQ(s.kind, ShapeKind::Oval);
    expect_unit_area_centred(s);
    expect_arcs_normalised(s);
  }
}

TEST(OvalTest, MomentsMatchGridIntegration) {
  for (const OvalParams& p : kOvalGridCases) {
    SCOPED_TRACE(p.aspect_ratio);
    expect_matches_grid(make_oval(p));
  }
}

TEST(OvalTest, ExtentsMatchClosedForm) {
  const double eps = 1e-9;
  for (const OvalParams& p : kOvalCases) {
    SCOPED_TRACE(p.aspect_ratio);
    const ShapeTemplate s = make_oval(p);
    const OvalGeometry g = expected_oval(p);
    EXPECT_TRUE(contains(s, Vec2(g.a - eps, 0.0)));
    EXPECT_FALSE(contains(s, Vec2(g.a + eps, 0.0)));
    EXPECT_TRUE(contains(s, Vec2(-g.a + eps, 0.0)));
    EXPECT_FALSE(contains(s, Vec2(-g.a - eps, 0.0)));
    EXPECT_TRUE(contains(s, Vec2(0.0, g.b - eps)));
    EXPECT_FALSE(contains(s, Vec2(0.0, g.b + eps)));
    EXPECT_TRUE(contains(s, Vec2(0.0, -g.b + eps)));
    EXPECT_FALSE(contains(s, Vec2(0.0, -g.b - eps)));
    EXPECT_NEAR(s.bounding_radius, g.a, 1e-12);
  }
}

TEST(OvalTest, ContainsMatchesOutline) {
  for (const OvalParams& p : kOvalGridCases) {
    SCOPED_TRACE(p.aspect_ratio);
    expect_contains_matches_outline(make_oval(p));
  }
}

TEST(OvalTest, ArcsTangentAtJunctions) {
  for (const OvalParams& p : kOvalCases) {
    SCOPED_TRACE(p.aspect_ratio);
    const ShapeTemplate s = make_oval(p);
    ASSERT_EQ(s.circles.size(), 4u);
    ASSERT_EQ(s.arcs.size(), 4u);
    expect_closed_chain(s);
    double turning = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      const OutlineArc& arc = s.arcs[i];
      const OutlineArc& next = s.arcs[(i + 1) % 4];
      // CCW arcs: the tangent is perp(outward normal), so equal normals mean equal tangents.
      const Vec2 t_end = perp(unit(arc.start + arc.span));
      const Vec2 t_next = perp(unit(next.start));
      EXPECT_NEAR((t_end - t_next).norm(), 0.0, 1e-12) << "junction " << i;
      turning += arc.span;
      EXPECT_EQ(s.circles[i].history_group, 0);
    }
    EXPECT_NEAR(turning, 2.0 * kPi, 1e-12);  // a smooth convex outline turns once
    EXPECT_EQ(s.history_groups, 1);
  }
}

TEST(OvalTest, AspectRatioAndMajorAxis) {
  for (const OvalParams& p : kOvalCases) {
    SCOPED_TRACE(p.aspect_ratio);
    const ShapeTemplate s = make_oval(p);
    const OvalGeometry g = expected_oval(p);
    // Half-length from the right end circle, half-width from the top side circle.
    const double a = s.circles[0].center.x() + s.circles[0].radius;
    const double b = s.circles[1].center.y() + s.circles[1].radius;
    EXPECT_NEAR(a / b, p.aspect_ratio, 1e-12);
    EXPECT_NEAR(a, g.a, 1e-12);
    EXPECT_NEAR(s.circles[0].radius, g.r1, 1e-12);
    EXPECT_NEAR(s.circles[1].radius, g.r2, 1e-12);
    EXPECT_LT(s.circles[1].center.y(), 0.0);  // the top arc's centre is below the origin
    const AreaProperties m = arc_region_properties(s.circles, s.arcs);
    EXPECT_GT(m.ixx, m.iyy);
    EXPECT_NEAR(m.ixy, 0.0, 1e-14);
  }
}

TEST(OvalTest, InvalidParametersThrow) {
  expect_invalid([] { make_oval({1.0, 1.0}); }, "aspect_ratio");
  expect_invalid([] { make_oval({0.8, 1.0}); }, "aspect_ratio");
  expect_invalid([] { make_oval({std::nan(""), 1.0}); }, "aspect_ratio");
  expect_invalid([] { make_oval({std::numeric_limits<double>::infinity(), 1.0}); }, "aspect_ratio");
  expect_invalid([] { make_oval({1.3, 0.0}); }, "end_radius_factor");
  expect_invalid([] { make_oval({1.3, -1.0}); }, "end_radius_factor");
  expect_invalid([] { make_oval({1.3, 1.3}); }, "end_radius_factor");  // r1 = b
  expect_invalid([] { make_oval({1.3, 2.0}); }, "end_radius_factor");
  expect_invalid([] { make_oval({1.3, 2.0}); }, "end_radius_factor = 2 ");
}

TEST(NobbyTest, UnitAreaCentred) {
  for (const NobbyParams& p : kNobbyCases) {
    SCOPED_TRACE(p.satellites);
    const ShapeTemplate s = make_nobby(p);
    EXPECT_EQ(s.kind, ShapeKind::Nobby);
    expect_unit_area_centred(s);
    expect_arcs_normalised(s);
    // Union area against the closed-form lens decomposition.
    EXPECT_NEAR(s.circles[0].radius, expected_nobby_scale(p), 1e-12);
  }
}

TEST(NobbyTest, MomentsMatchGridIntegration) {
  for (const NobbyParams& p : kNobbyGridCases) {
    SCOPED_TRACE(p.satellites);
    expect_matches_grid(make_nobby(p));
  }
}

TEST(NobbyTest, ContainsMatchesOutline) {
  for (const NobbyParams& p : kNobbyGridCases) {
    SCOPED_TRACE(p.satellites);
    expect_contains_matches_outline(make_nobby(p));
  }
}

TEST(NobbyTest, DefaultsHaveTenArcsAndSixGroups) {
  const ShapeTemplate s = make_nobby();
  ASSERT_EQ(s.circles.size(), 6u);
  EXPECT_EQ(s.arcs.size(), 10u);
  EXPECT_EQ(s.history_groups, 6);
  for (std::size_t i = 0; i < s.circles.size(); ++i) EXPECT_EQ(s.circles[i].history_group, static_cast<int>(i));
  // The first satellite is on the +x axis, and the chain starts with its arc.
  EXPECT_NEAR(s.circles[1].center.y(), 0.0, 1e-15);
  EXPECT_GT(s.circles[1].center.x(), 0.0);
  EXPECT_EQ(s.arcs[0].circle, 1);
}

TEST(NobbyTest, OutlineIsClosedChain) {
  for (const NobbyParams& p : kNobbyCases) {
    SCOPED_TRACE(p.satellites);
    const ShapeTemplate s = make_nobby(p);
    EXPECT_EQ(s.arcs.size(), static_cast<std::size_t>(2 * p.satellites));
    expect_closed_chain(s);
  }
}

TEST(NobbyTest, ExposedArcsSitBetweenAndOnSatellites) {
  for (const NobbyParams& p : kNobbyCases) {
    SCOPED_TRACE(p.satellites);
    const ShapeTemplate s = make_nobby(p);
    const int n = p.satellites;
    const double rho = p.satellite_radius_ratio, d = p.satellite_distance_ratio;
    // Law of cosines: half-angles of the central/satellite chords, from each centre.
    const double alpha = std::acos((1.0 + d * d - rho * rho) / (2.0 * d));
    const double beta = std::acos((rho * rho + d * d - 1.0) / (2.0 * rho * d));
    int central = 0;
    for (const OutlineArc& arc : s.arcs) {
      const double mid = arc.start + 0.5 * arc.span;
      if (arc.circle == 0) {
        ++central;
        EXPECT_NEAR(arc.span, 2.0 * kPi / n - 2.0 * alpha, 1e-12);
        // The mid direction is halfway between two satellites, none of which the arc faces.
        const double k = wrap_angle(mid) / (2.0 * kPi / n) - 0.5;
        EXPECT_NEAR(k, std::round(k), 1e-12);
        for (int j = 0; j < n; ++j) EXPECT_FALSE(arc_contains_direction(arc, 2.0 * kPi * j / n));
      } else {
        const double theta = 2.0 * kPi * (arc.circle - 1) / n;
        EXPECT_NEAR(arc.span, 2.0 * (kPi - beta), 1e-12);
        EXPECT_NEAR(std::remainder(mid - theta, 2.0 * kPi), 0.0, 1e-12);
      }
    }
    EXPECT_EQ(central, n);
  }
}

TEST(NobbyTest, TipAndNotchMatchClosedForm) {
  const double eps = 1e-9;
  for (const NobbyParams& p : kNobbyCases) {
    SCOPED_TRACE(p.satellites);
    const ShapeTemplate s = make_nobby(p);
    const double scale = expected_nobby_scale(p);
    const double tip = scale * (p.satellite_distance_ratio + p.satellite_radius_ratio);
    EXPECT_NEAR(s.bounding_radius, tip, 1e-12);
    for (int k = 0; k < p.satellites; ++k) {
      const Vec2 sat = unit(2.0 * kPi * k / p.satellites);
      EXPECT_TRUE(contains(s, (tip - eps) * sat));
      EXPECT_FALSE(contains(s, (tip + eps) * sat));
      // The notch bottom lies on the central circle, halfway between neighbours.
      const Vec2 notch = unit(2.0 * kPi * (k + 0.5) / p.satellites);
      EXPECT_TRUE(contains(s, (scale - eps) * notch));
      EXPECT_FALSE(contains(s, (scale + eps) * notch));
    }
  }
}

TEST(NobbyTest, InvalidParametersThrow) {
  expect_invalid([] { make_nobby({1, 0.5, 1.0}); }, "satellites");
  expect_invalid([] { make_nobby({0, 0.5, 1.0}); }, "satellites");
  expect_invalid([] { make_nobby({5, 0.0, 1.0}); }, "satellite_radius_ratio");
  expect_invalid([] { make_nobby({5, std::nan(""), 1.0}); }, "satellite_radius_ratio");
  expect_invalid([] { make_nobby({5, 0.5, -1.0}); }, "satellite_distance_ratio");
  expect_invalid([] { make_nobby({5, 0.5, 2.0}); }, "overlap");    // d - rho >= R: disconnected
  expect_invalid([] { make_nobby({5, 0.2, 0.7}); }, "protrude");   // d + rho <= R
  expect_invalid([] { make_nobby({5, 0.6, 1.0}); }, "notch");      // d sin(36 deg) < rho
  expect_invalid([] { make_nobby({5, 0.6, 1.0}); }, "satellite_radius_ratio = 0.6 ");
}

TEST(OutlinePolygonTest, CounterClockwiseAndOnBoundary) {
  const std::vector<ShapeTemplate> shapes = {make_circle(), make_oval(), make_nobby(),
                                             make_nobby({3, 0.6, 0.9})};
  for (const ShapeTemplate& s : shapes) {
    SCOPED_TRACE(std::string(to_string(s.kind)));
    const std::vector<Vec2> poly = outline_polygon(s, 64.0);
    ASSERT_GE(poly.size(), 3u);
    EXPECT_NEAR(polygon_area(poly), kUnitArea, 1e-4);  // chord error ~ (1/64)^2 / 6 relative
    for (const Vec2& v : poly) {
      // On an outline circle, and radially on the boundary (these shapes are star-shaped
      // about the centroid along the outline's rays).
      double min_gap = 1e300;
      for (const OutlineCircle& c : s.circles) min_gap = std::min(min_gap, std::abs((v - c.center).norm() - c.radius));
      EXPECT_NEAR(min_gap, 0.0, 1e-12);
      EXPECT_TRUE(contains(s, v * (1.0 - 1e-9)));
      EXPECT_FALSE(contains(s, v * (1.0 + 1e-9)));
    }
  }
  EXPECT_EQ(outline_polygon(make_circle(), 0.0).size(), 3u);
}

TEST(OutlinePolygonTest, ChainsArcsStoredOutOfOrder) {
  ShapeTemplate s = make_nobby();
  std::reverse(s.arcs.begin(), s.arcs.end());
  const std::vector<Vec2> poly = outline_polygon(s, 64.0);
  EXPECT_NEAR(polygon_area(poly), kUnitArea, 1e-4);
  double longest = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) longest = std::max(longest, (poly[(i + 1) % poly.size()] - poly[i]).norm());
  EXPECT_LT(longest, 0.5 / 64.0 + 1e-12);  // consecutive vertices are neighbours on one arc
}

}  // namespace
}  // namespace granbend
