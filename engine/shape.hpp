#pragma once
// Particle outlines as chains of circular arcs: circles, four-arc ovals, nobbies.
//
// Every outline is a closed, counter-clockwise chain of circular arcs, each arc
// a piece of one "outline circle". Contact detection (contact.hpp) works on the
// outline circles and accepts a contact only when its point lies on an arc of
// both bodies; mass properties come from Green's theorem over the same arcs, so
// geometry and inertia can never disagree.
//
// A template is built at unit size: the diameter of the circle of equal area
// (the "equivalent diameter") is 1. A particle of size s scales all lengths by
// s, so the 0.56D-1.7D size range means the same area range for every shape.
#include <string>
#include <string_view>
#include <vector>

#include "vec2.hpp"

namespace granbend {

enum class ShapeKind { Circle, Oval, Nobby };

std::string_view to_string(ShapeKind kind);
// Parses "circle", "oval", "nobby"; returns false for anything else.
bool parse_shape_kind(std::string_view name, ShapeKind& out);

// Four-arc oval (physics.md, "Four-arc ovals"): half-length a, half-width b.
struct OvalParams {
  double aspect_ratio = 1.3;  // a / b, > 1
  // End-arc radius r1 as a fraction of b^2/a (the ellipse's end curvature
  // radius); 1 by default, must keep 0 < r1 < b.
  double end_radius_factor = 1.0;
};

// Nobby: a central circle of radius R and n satellites of radius rho whose
// centres lie at distance d from the centre, 360/n degrees apart.
// Ratios are relative to R. Valid when the union is connected (d - rho < R),
// satellites protrude (d + rho > R) and neighbouring satellites do not touch
// (d sin(pi/n) > rho), so that the outline has notches.
struct NobbyParams {
  int satellites = 5;
  double satellite_radius_ratio = 0.5;     // rho / R
  double satellite_distance_ratio = 1.0;   // d / R
};

// One circle of an outline, in the body frame (centroid at the origin).
struct OutlineCircle {
  Vec2 center;
  double radius;
  // Contacts are identified by (body, body, history group, history group):
  // the arcs of one convex piece share a group, so a contact sliding across an
  // oval's arc junction keeps its tangential history. Circles and ovals have
  // one group (0); each circle of a nobby is a group of its own.
  int history_group;
};

// A counter-clockwise arc of an outline circle: directions from the circle's
// centre in [start, start + span], body-frame angles in radians.
struct OutlineArc {
  int circle;   // index into ShapeTemplate::circles
  double start; // in [0, 2 pi)
  double span;  // in (0, 2 pi]; 2 pi for a full circle
};

struct ShapeTemplate {
  ShapeKind kind = ShapeKind::Circle;
  std::vector<OutlineCircle> circles;
  std::vector<OutlineArc> arcs;
  // At unit equivalent diameter:
  double area = 0.0;              // = pi / 4 by construction
  double polar_moment = 0.0;      // integral of |r|^2 dA about the centroid
  double bounding_radius = 0.0;   // max distance from the centroid to the outline
  int history_groups = 1;
};

struct AreaProperties {
  double area = 0.0;
  Vec2 centroid = Vec2::Zero();
  double polar_moment = 0.0;  // about the centroid
  // Second moments about the centroid: integrals of x^2, y^2, x*y.
  double ixx = 0.0, iyy = 0.0, ixy = 0.0;
};

ShapeTemplate make_circle();
// Throws std::invalid_argument with a message naming the bad parameter.
ShapeTemplate make_oval(const OvalParams& params = {});
ShapeTemplate make_nobby(const NobbyParams& params = {});

// Area properties of the region bounded by the given CCW arcs (Green's theorem,
// integrated per arc by Gauss-Legendre quadrature, exact to round-off for
// these trigonometric integrands).
AreaProperties arc_region_properties(const std::vector<OutlineCircle>& circles,
                                     const std::vector<OutlineArc>& arcs);

// Point-in-outline test at unit size (for tests and rendering): inside the
// union of the outline circles' arcs' region. Uses the shape's construction
// (union of circles for nobbies, intersection logic for ovals).
bool contains(const ShapeTemplate& shape, const Vec2& p);

// Outline sampled as a closed polygon (CCW, unit size, body frame) with about
// `points_per_radian` points per radian of arc; for rendering and tests.
std::vector<Vec2> outline_polygon(const ShapeTemplate& shape, double points_per_radian = 8.0);

// True when `direction` (an angle) lies on the arc's span (closed interval,
// with tolerance `tol` radians).
bool arc_contains_direction(const OutlineArc& arc, double direction, double tol = 0.0);

}  // namespace granbend
