#include "engine/shape.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace granbend {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kUnitArea = kPi / 4.0;  // area of the unit equivalent diameter

// wrap_angle can round a tiny negative angle up to exactly 2 pi; arc starts must be < 2 pi.
double wrap_start(double a) {
  const double w = wrap_angle(a);
  return w >= kTwoPi ? 0.0 : w;
}

Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

Vec2 arc_point(const std::vector<OutlineCircle>& circles, const OutlineArc& arc, double angle) {
  const OutlineCircle& c = circles[static_cast<std::size_t>(arc.circle)];
  return c.center + c.radius * unit(angle);
}
Vec2 arc_start_point(const std::vector<OutlineCircle>& circles, const OutlineArc& arc) {
  return arc_point(circles, arc, arc.start);
}
Vec2 arc_end_point(const std::vector<OutlineCircle>& circles, const OutlineArc& arc) {
  return arc_point(circles, arc, arc.start + arc.span);
}

std::string format_value(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

[[noreturn]] void invalid(const std::string& message) { throw std::invalid_argument(message); }

// Nodes and weights of n-point Gauss-Legendre quadrature on [-1, 1] (Newton on P_n).
template <std::size_t N>
struct GaussLegendre {
  std::array<double, N> x{}, w{};
  GaussLegendre() {
    const int n = static_cast<int>(N);
    for (int i = 0; i < (n + 1) / 2; ++i) {
      // Tricomi's initial guess for the i-th root, then Newton.
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int iter = 0; iter < 100; ++iter) {
        double p0 = 1.0, p1 = 0.0;
        for (int k = 1; k <= n; ++k) {  // Bonnet's recursion
          const double p2 = p1;
          p1 = p0;
          p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
        }
        dp = n * (z * p0 - p1) / (z * z - 1.0);
        const double dz = p0 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      const double wi = 2.0 / ((1.0 - z * z) * dp * dp);
      const auto lo = static_cast<std::size_t>(i);
      const auto hi = N - 1 - lo;
      x[lo] = -z;
      x[hi] = z;
      w[lo] = wi;
      w[hi] = wi;
    }
  }
};

const GaussLegendre<32>& gauss_legendre_32() {
  static const GaussLegendre<32> rule;
  return rule;
}

// Order the arcs into a closed chain: each arc's end point meets the next arc's start point.
std::vector<std::size_t> chain_order(const std::vector<OutlineCircle>& circles,
                                     const std::vector<OutlineArc>& arcs, std::size_t first) {
  std::vector<std::size_t> order;
  if (arcs.empty()) return order;
  std::vector<bool> used(arcs.size(), false);
  order.push_back(first);
  used[first] = true;
  while (order.size() < arcs.size()) {
    const Vec2 end = arc_end_point(circles, arcs[order.back()]);
    std::size_t best = arcs.size();
    double best_dist = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < arcs.size(); ++j) {
      if (used[j]) continue;
      const double dist = (arc_start_point(circles, arcs[j]) - end).norm();
      if (dist < best_dist) {
        best_dist = dist;
        best = j;
      }
    }
    used[best] = true;
    order.push_back(best);
  }
  return order;
}

// The parts of each circle's boundary not inside any other circle: the outline of the union.
std::vector<OutlineArc> exposed_arcs(const std::vector<OutlineCircle>& circles) {
  constexpr double kMinSpan = 1e-12;
  std::vector<OutlineArc> arcs;
  for (std::size_t i = 0; i < circles.size(); ++i) {
    const OutlineCircle& ci = circles[i];
    struct Interval {
      double start, length;
    };
    std::vector<Interval> covered;
    bool fully_covered = false;
    for (std::size_t j = 0; j < circles.size() && !fully_covered; ++j) {
      if (j == i) continue;
      const OutlineCircle& cj = circles[j];
      const Vec2 delta = cj.center - ci.center;
      const double d = delta.norm();
      if (d + ci.radius <= cj.radius) {
        fully_covered = true;
      } else if (d >= ci.radius + cj.radius || d + cj.radius <= ci.radius) {
        continue;  // disjoint, or circle j lies inside circle i
      } else {
        // Law of cosines: half-angle, seen from ci's centre, of the chord shared with cj.
        const double c = (ci.radius * ci.radius + d * d - cj.radius * cj.radius) / (2.0 * ci.radius * d);
        const double half = std::acos(std::clamp(c, -1.0, 1.0));
        const double toward = std::atan2(delta.y(), delta.x());
        covered.push_back({wrap_start(toward - half), 2.0 * half});
      }
    }
    if (fully_covered) continue;
    const int circle = static_cast<int>(i);
    if (covered.empty()) {
      arcs.push_back({circle, 0.0, kTwoPi});
      continue;
    }
    // Sweep once round the circle from the smallest covered start; the gaps are exposed.
    std::sort(covered.begin(), covered.end(),
              [](const Interval& a, const Interval& b) { return a.start < b.start; });
    const double sweep_end = covered.front().start + kTwoPi;
    double reach = covered.front().start + covered.front().length;
    auto emit_gap = [&](double from, double to) {
      if (to - from > kMinSpan) arcs.push_back({circle, wrap_start(from), to - from});
    };
    for (std::size_t k = 1; k < covered.size(); ++k) {
      if (covered[k].start > reach) emit_gap(reach, covered[k].start);
      reach = std::max(reach, covered[k].start + covered[k].length);
    }
    if (reach < sweep_end) emit_gap(reach, sweep_end);
  }
  return arcs;
}

double arcs_bounding_radius(const std::vector<OutlineCircle>& circles,
                            const std::vector<OutlineArc>& arcs) {
  double r_max = 0.0;
  for (const OutlineArc& arc : arcs) {
    const OutlineCircle& c = circles[static_cast<std::size_t>(arc.circle)];
    // A point c + r u is farthest from the origin when u points along c, else at an end point.
    r_max = std::max({r_max, arc_start_point(circles, arc).norm(), arc_end_point(circles, arc).norm()});
    const double dc = c.center.norm();
    if (dc == 0.0) {
      r_max = std::max(r_max, c.radius);
    } else if (arc_contains_direction(arc, std::atan2(c.center.y(), c.center.x()))) {
      r_max = std::max(r_max, dc + c.radius);
    }
  }
  return r_max;
}

void scale_circles(std::vector<OutlineCircle>& circles, double s) {
  for (OutlineCircle& c : circles) {
    c.center *= s;
    c.radius *= s;
  }
}

// Scales the circles to unit equivalent diameter and fills the mass properties.
ShapeTemplate finish_template(ShapeKind kind, std::vector<OutlineCircle> circles,
                              std::vector<OutlineArc> arcs, int history_groups) {
  const AreaProperties raw = arc_region_properties(circles, arcs);
  scale_circles(circles, std::sqrt(kUnitArea / raw.area));  // area scales with the square
  const AreaProperties props = arc_region_properties(circles, arcs);
  ShapeTemplate shape;
  shape.kind = kind;
  shape.area = props.area;
  shape.polar_moment = props.polar_moment;
  shape.bounding_radius = arcs_bounding_radius(circles, arcs);
  shape.history_groups = history_groups;
  shape.circles = std::move(circles);
  shape.arcs = std::move(arcs);
  return shape;
}

}  // namespace

std::string_view to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Circle: return "circle";
    case ShapeKind::Oval: return "oval";
    case ShapeKind::Nobby: return "nobby";
  }
  return "unknown";
}

bool parse_shape_kind(std::string_view name, ShapeKind& out) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    if (name == to_string(kind)) {
      out = kind;
      return true;
    }
  }
  return false;
}

ShapeTemplate make_circle() {
  return finish_template(ShapeKind::Circle, {{Vec2::Zero(), 0.5, 0}}, {{0, 0.0, kTwoPi}}, 1);
}

// Circle layout (contains() relies on it): 0 right end, 1 top side, 2 left end, 3 bottom side;
// the arcs follow in the same CCW order.
ShapeTemplate make_oval(const OvalParams& params) {
  const double aspect = params.aspect_ratio;
  const double factor = params.end_radius_factor;
  if (!std::isfinite(aspect) || !(aspect > 1.0)) {
    invalid("make_oval: aspect_ratio = " + format_value(aspect) + " must be finite and > 1");
  }
  if (!std::isfinite(factor) || !(factor > 0.0)) {
    invalid("make_oval: end_radius_factor = " + format_value(factor) + " must be finite and > 0");
  }
  // Built at b = 1, then scaled to unit equivalent diameter.
  const double b = 1.0;
  const double a = aspect * b;
  const double r1 = factor * b * b / a;
  if (!(r1 < b)) {
    invalid("make_oval: end_radius_factor = " + format_value(factor) + " gives end radius r1 = " +
            format_value(r1) + " b, which must be < b (end_radius_factor < aspect_ratio = " +
            format_value(aspect) + ")");
  }
  // Internal tangency |C_end - C_side| = r2 - r1 (physics.md, "Four-arc ovals").
  const double r2 = ((a - r1) * (a - r1) + b * b - r1 * r1) / (2.0 * (b - r1));
  if (!std::isfinite(r2)) {
    invalid("make_oval: side radius r2 = " + format_value(r2) + " is not finite (aspect_ratio = " +
            format_value(aspect) + ", end_radius_factor = " + format_value(factor) + ")");
  }
  // Junctions lie on the line from a side centre through an end centre.
  const double phi = std::atan2(r2 - b, a - r1);
  std::vector<OutlineCircle> circles = {
      {{a - r1, 0.0}, r1, 0},
      {{0.0, -(r2 - b)}, r2, 0},
      {{-(a - r1), 0.0}, r1, 0},
      {{0.0, r2 - b}, r2, 0},
  };
  std::vector<OutlineArc> arcs = {
      {0, wrap_start(-phi), 2.0 * phi},
      {1, phi, kPi - 2.0 * phi},
      {2, kPi - phi, 2.0 * phi},
      {3, kPi + phi, kPi - 2.0 * phi},
  };
  return finish_template(ShapeKind::Oval, std::move(circles), std::move(arcs), 1);
}

// Circle layout: 0 central (R = 1 before scaling), k = 1..n satellite k-1 at angle 2 pi (k-1) / n.
ShapeTemplate make_nobby(const NobbyParams& params) {
  const int n = params.satellites;
  const double rho = params.satellite_radius_ratio;
  const double d = params.satellite_distance_ratio;
  if (n < 2) invalid("make_nobby: satellites = " + std::to_string(n) + " must be >= 2");
  if (!std::isfinite(rho) || !(rho > 0.0)) {
    invalid("make_nobby: satellite_radius_ratio = " + format_value(rho) + " must be finite and > 0");
  }
  if (!std::isfinite(d) || !(d > 0.0)) {
    invalid("make_nobby: satellite_distance_ratio = " + format_value(d) + " must be finite and > 0");
  }
  if (!(d - rho < 1.0)) {
    invalid("make_nobby: satellite_distance_ratio - satellite_radius_ratio = " + format_value(d) +
            " - " + format_value(rho) + " must be < 1 so that satellites overlap the central circle");
  }
  if (!(d + rho > 1.0)) {
    invalid("make_nobby: satellite_distance_ratio + satellite_radius_ratio = " + format_value(d) +
            " + " + format_value(rho) + " must be > 1 so that satellites protrude");
  }
  const double half_gap = d * std::sin(kPi / n);
  if (!(half_gap > rho)) {
    invalid("make_nobby: satellite_distance_ratio * sin(pi / satellites) = " + format_value(half_gap) +
            " must be > satellite_radius_ratio = " + format_value(rho) +
            " so that neighbouring satellites leave a notch");
  }
  std::vector<OutlineCircle> circles;
  circles.push_back({Vec2::Zero(), 1.0, 0});
  for (int k = 0; k < n; ++k) circles.push_back({d * unit(kTwoPi * k / n), rho, k + 1});
  const std::vector<OutlineArc> arcs = exposed_arcs(circles);
  // Store the arcs as a CCW chain beginning with the first satellite's arc.
  std::size_t first = 0;
  while (first < arcs.size() && arcs[first].circle != 1) ++first;
  std::vector<OutlineArc> chained;
  for (std::size_t idx : chain_order(circles, arcs, first < arcs.size() ? first : 0)) {
    chained.push_back(arcs[idx]);
  }
  return finish_template(ShapeKind::Nobby, std::move(circles), std::move(chained), n + 1);
}

AreaProperties arc_region_properties(const std::vector<OutlineCircle>& circles,
                                     const std::vector<OutlineArc>& arcs) {
  const auto& gl = gauss_legendre_32();
  // Raw moments about the origin by Green's theorem: A = 1/2 ∮ (x dy - y dx), Sx = ∮ x^2/2 dy,
  // Sy = -∮ y^2/2 dx, Ixx = ∮ x^3/3 dy, Iyy = -∮ y^3/3 dx, Ixy = ∮ x^2 y/2 dy.
  double area = 0.0, sx = 0.0, sy = 0.0, ixx = 0.0, iyy = 0.0, ixy = 0.0;
  for (const OutlineArc& arc : arcs) {
    const OutlineCircle& c = circles[static_cast<std::size_t>(arc.circle)];
    // Pieces of at most pi/2 keep 32-point quadrature at round-off for these trig polynomials.
    const int pieces = std::max(1, static_cast<int>(std::ceil(arc.span / (kPi / 2.0) - 1e-12)));
    const double h = arc.span / pieces;
    for (int piece = 0; piece < pieces; ++piece) {
      const double mid = arc.start + (piece + 0.5) * h;
      for (std::size_t q = 0; q < gl.x.size(); ++q) {
        const double t = mid + 0.5 * h * gl.x[q];
        const double w = 0.5 * h * gl.w[q];
        const double ct = std::cos(t), st = std::sin(t);
        const double x = c.center.x() + c.radius * ct;
        const double y = c.center.y() + c.radius * st;
        const double dx = -c.radius * st * w;
        const double dy = c.radius * ct * w;
        area += 0.5 * (x * dy - y * dx);
        sx += 0.5 * x * x * dy;
        sy -= 0.5 * y * y * dx;
        ixx += x * x * x / 3.0 * dy;
        iyy -= y * y * y / 3.0 * dx;
        ixy += 0.5 * x * x * y * dy;
      }
    }
  }
  AreaProperties props;
  props.area = area;
  if (area != 0.0) props.centroid = Vec2(sx / area, sy / area);
  const Vec2& g = props.centroid;
  // Parallel-axis theorem: shift the second moments to the centroid.
  props.ixx = ixx - area * g.x() * g.x();
  props.iyy = iyy - area * g.y() * g.y();
  props.ixy = ixy - area * g.x() * g.y();
  props.polar_moment = props.ixx + props.iyy;
  return props;
}

bool contains(const ShapeTemplate& shape, const Vec2& p) {
  const auto inside = [&p](const OutlineCircle& c) { return (p - c.center).norm() <= c.radius; };
  switch (shape.kind) {
    case ShapeKind::Circle:
    case ShapeKind::Nobby:
      return std::any_of(shape.circles.begin(), shape.circles.end(), inside);
    case ShapeKind::Oval: {
      // By symmetry work in the first quadrant. The line from the top side centre through the
      // right end centre splits it: beyond the line the oval is the end disc's wedge, before it
      // the side disc's (the oval is convex and lies inside the side disc).
      const OutlineCircle& end = shape.circles[0];
      const OutlineCircle& side = shape.circles[1];
      const Vec2 q(std::abs(p.x()), std::abs(p.y()));
      const bool beyond_junction_line = cross(end.center - side.center, q - side.center) < 0.0;
      const OutlineCircle& c = beyond_junction_line ? end : side;
      return (q - c.center).norm() <= c.radius;
    }
  }
  return false;
}

std::vector<Vec2> outline_polygon(const ShapeTemplate& shape, double points_per_radian) {
  std::vector<Vec2> polygon;
  if (shape.arcs.empty()) return polygon;
  const int min_points = shape.arcs.size() == 1 ? 3 : 1;  // a lone full circle needs a triangle at least
  for (std::size_t idx : chain_order(shape.circles, shape.arcs, 0)) {
    const OutlineArc& arc = shape.arcs[idx];
    double want = std::ceil(arc.span * points_per_radian);
    if (!(want >= min_points)) want = min_points;  // also catches NaN
    const int m = static_cast<int>(std::min(want, 1e7));
    // Each arc contributes its start and interior points; its end is the next arc's start.
    for (int j = 0; j < m; ++j) polygon.push_back(arc_point(shape.circles, arc, arc.start + arc.span * j / m));
  }
  return polygon;
}

bool arc_contains_direction(const OutlineArc& arc, double direction, double tol) {
  if (arc.span + 2.0 * tol >= kTwoPi) return true;
  const double offset = wrap_angle(direction - arc.start);
  return offset <= arc.span + tol || offset >= kTwoPi - tol;
}

}  // namespace granbend
