// The Snapshot copied from the engine: outlines (area, triangulation), roles, rotation and
// displacement since a reference, coordination, mobilised friction, contacts (through the contact
// point for nobbies, periodic images), boundaries. No GL.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "engine/flexible_boundary.hpp"
#include "render/colour.hpp"
#include "render/snapshot.hpp"
#include "tests/render/scene_fixtures.hpp"

namespace gr = granbend::render;
namespace gt = granbend::test;
using granbend::Vec2;
using granbend::World;

namespace {

double polygon_area(const Vec2* p, std::size_t n) {
  double a = 0.0;
  for (std::size_t k = 0; k < n; ++k) a += granbend::cross(p[k], p[(k + 1) % n]);
  return 0.5 * a;
}

double triangles_area(const gr::OutlineTemplate& t) {
  double a = 0.0;
  for (std::size_t k = 0; k + 2 < t.triangles.size(); k += 3) {
    const Vec2 &p = t.polygon[t.triangles[k]], &q = t.polygon[t.triangles[k + 1]], &r = t.polygon[t.triangles[k + 2]];
    const double s = 0.5 * granbend::cross(q - p, r - p);
    EXPECT_GT(s, 0.0) << "triangle " << k / 3 << " is not CCW";
    a += s;
  }
  return a;
}

}  // namespace

TEST(Snapshot, OutlineTemplatesAreTriangulatedExactly) {
  for (granbend::ShapeKind kind : {granbend::ShapeKind::Circle, granbend::ShapeKind::Oval, granbend::ShapeKind::Nobby}) {
    SCOPED_TRACE(std::string(granbend::to_string(kind)));
    granbend::ShapeSpec spec;
    spec.kind = kind;
    const gr::OutlineTemplate t = gr::make_outline_template(granbend::make_shape(spec));
    ASSERT_GE(t.polygon.size(), 20u);
    EXPECT_EQ(t.triangles.size(), 3 * (t.polygon.size() - 2));
    const double area = polygon_area(t.polygon.data(), t.polygon.size());
    EXPECT_NEAR(area, granbend::kPi / 4.0, 0.02);  // unit equivalent diameter, sampled outline
    EXPECT_NEAR(triangles_area(t), area, 1e-12);   // the triangles tile the outline (non-convex too)
    EXPECT_GT(t.x_reach, 0.3);
    EXPECT_LT(t.x_reach, 1.0);
  }
  granbend::ShapeSpec oval;
  oval.kind = granbend::ShapeKind::Oval;
  oval.oval.aspect_ratio = 1.6;
  const gr::OutlineTemplate t = gr::make_outline_template(granbend::make_shape(oval));
  // The body x axis is the long axis: a = sqrt(1.6) / 2 for an ellipse of the same area.
  EXPECT_NEAR(t.x_reach, std::sqrt(1.6) / 2.0, 0.03);
}

TEST(Snapshot, PlacesOutlinesAndCopiesContacts) {
  const World w = gt::circle_cluster();
  const gr::Snapshot s = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  ASSERT_EQ(s.count(), w.particles.count());
  ASSERT_EQ(s.templates.size(), 1u);
  EXPECT_EQ(s.contacts.size(), w.contacts.size());
  EXPECT_GE(s.contacts.size(), 6u);
  int coordination = 0;
  for (std::size_t k = 0; k < s.count(); ++k) {
    const gr::SnapshotParticle& p = s.particles[k];
    EXPECT_EQ(p.role, gr::Role::Interior);
    EXPECT_EQ(p.rotation, 0.0);
    EXPECT_EQ(p.outline_count, s.templates[0].polygon.size());
    EXPECT_NEAR(polygon_area(s.outline(k), p.outline_count), granbend::kPi / 4.0 * p.size * p.size, 0.02 * p.size * p.size);
    // The outline is the template's, turned and placed: its first point is at the body angle.
    const Vec2 r = s.outline(k)[0] - p.position;
    EXPECT_NEAR(r.norm(), 0.5 * p.size, 1e-9);
    coordination += p.coordination;
    for (std::uint32_t i = 0; i < p.outline_count; ++i) {
      const Vec2& q = s.outline(k)[i];
      EXPECT_TRUE(q.x() >= s.bounds.x0 && q.x() <= s.bounds.x1 && q.y() >= s.bounds.y0 && q.y() <= s.bounds.y1);
    }
  }
  EXPECT_EQ(coordination, static_cast<int>(2 * s.contacts.size()));
  for (const gr::SnapshotContact& c : s.contacts) {
    EXPECT_FALSE(c.via_point);
    EXPECT_FALSE(c.wrapped());
    EXPECT_GT(c.fn, 0.0);
    EXPECT_NEAR((c.a - s.particles[c.i].position).norm(), 0.0, 1e-12);
    EXPECT_NEAR((c.b - s.particles[c.j].position).norm(), 0.0, 1e-12);
  }
  EXPECT_GT(s.mean_fn, 0.0);
  EXPECT_GE(s.max_fn, s.mean_fn);
  EXPECT_FALSE(s.periodic);
  EXPECT_FALSE(s.has_flexible_boundary);
  EXPECT_FALSE(s.has_rve);
  EXPECT_EQ(s.text.step, w.step_count);
}

TEST(Snapshot, NobbyContactsGoThroughTheContactPoint) {
  const World w = gt::nobby_cluster();
  const gr::Snapshot s = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  ASSERT_FALSE(s.contacts.empty());
  EXPECT_EQ(s.templates[0].kind, granbend::ShapeKind::Nobby);
  for (const gr::SnapshotContact& c : s.contacts) EXPECT_TRUE(c.via_point);
}

TEST(Snapshot, RolesRotationDisplacementWithBoundaryRveAndReference) {
  const auto& c = gt::bending_case();
  const gr::Snapshot s = gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference);
  ASSERT_EQ(s.count(), c.after.particles.count());
  EXPECT_TRUE(s.has_flexible_boundary && s.has_rve && s.has_reference);
  EXPECT_FALSE(s.periodic);

  const auto engine_roles = granbend::particle_roles(c.after, c.boundary);
  std::set<std::uint32_t> peripheral(c.rve.peripheral.begin(), c.rve.peripheral.end());
  std::size_t members = 0;
  for (std::size_t k = 0; k < s.count(); ++k) {
    const gr::Role r = s.particles[k].role;
    if (c.rve.member[k]) {
      ++members;
      EXPECT_EQ(r, peripheral.count(static_cast<std::uint32_t>(k)) ? gr::Role::RvePeripheral : gr::Role::RveInterior);
    } else if (engine_roles[k] == granbend::ParticleRole::Membrane) {
      EXPECT_EQ(r, gr::Role::Membrane);
    } else if (engine_roles[k] == granbend::ParticleRole::Side) {
      EXPECT_EQ(r, gr::Role::Side);
    } else {
      EXPECT_EQ(r, gr::Role::Outside);
    }
    EXPECT_NEAR(s.particles[k].rotation, c.after.particles.theta[k] - c.reference.theta[k], 1e-15);
    EXPECT_NEAR(s.particles[k].displacement,
                std::hypot(c.after.particles.x[k] - c.reference.x[k], c.after.particles.y[k] - c.reference.y[k]), 1e-15);
    EXPECT_GE(s.particles[k].mobilised_friction, 0.0);
    EXPECT_LE(s.particles[k].mobilised_friction, 1.0);
  }
  EXPECT_EQ(members, c.rve.members());

  // Mobilised friction: the largest |ft| / (mu fn) of the particle's contacts; 1 at a sliding one.
  for (const gr::SnapshotContact& k : s.contacts) {
    const double m = std::abs(k.ft) / (s.friction * k.fn);
    EXPECT_GE(s.particles[k.i].mobilised_friction, m - 1e-12);
    EXPECT_GE(s.particles[k.j].mobilised_friction, m - 1e-12);
    if (k.sliding) {
      EXPECT_NEAR(s.particles[k.i].mobilised_friction, 1.0, 1e-9);
    }
  }

  // Boundaries: the chain through the peripheral centres; the RVE polygons in world coordinates.
  ASSERT_EQ(s.flexible_chain.size(), c.boundary.chain.size());
  for (std::size_t k = 0; k < s.flexible_chain.size(); ++k) {
    EXPECT_EQ(s.flexible_chain[k], s.particles[c.boundary.chain[k]].position);
  }
  ASSERT_EQ(s.rve_through_centres.size(), c.rve.peripheral.size());
  for (std::size_t k = 0; k < s.rve_through_centres.size(); ++k) {
    EXPECT_NEAR((s.rve_through_centres[k] - s.particles[c.rve.peripheral[k]].position).norm(), 0.0, 1e-12);
  }
  EXPECT_GE(s.rve_encompassing.size(), 3u);

  // Without an RVE the roles mirror the engine's.
  const gr::Snapshot plain = gr::make_snapshot(c.after, &c.boundary, nullptr, nullptr);
  for (std::size_t k = 0; k < plain.count(); ++k) {
    EXPECT_EQ(static_cast<int>(plain.particles[k].role), static_cast<int>(engine_roles[k]));
    EXPECT_EQ(plain.particles[k].rotation, 0.0);
  }
}

TEST(Snapshot, PeriodicContactsKnowTheirImage) {
  const auto& c = gt::bending_case();
  const World& w = c.periodic;
  const gr::Snapshot s = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  EXPECT_TRUE(s.periodic);
  EXPECT_DOUBLE_EQ(s.cell.x1, w.cell.lx);
  EXPECT_DOUBLE_EQ(s.cell.y1, w.cell.ly);
  EXPECT_LE(s.bounds.x0, 0.0);
  EXPECT_GE(s.bounds.x1, w.cell.lx);
  int wrapped = 0;
  for (const gr::SnapshotContact& k : s.contacts) {
    if (!k.wrapped()) {
      EXPECT_NEAR((k.b - s.particles[k.j].position).norm(), 0.0, 1e-6);  // branch of the last force evaluation
      continue;
    }
    ++wrapped;
    const double mx = k.image_offset.x() / w.cell.lx, my = k.image_offset.y() / w.cell.ly;
    EXPECT_EQ(mx, std::round(mx));
    EXPECT_EQ(my, std::round(my));
    EXPECT_NEAR((k.b + k.image_offset - s.particles[k.j].position).norm(), 0.0, 1e-6);
  }
  EXPECT_GT(wrapped, 0);
}

TEST(Snapshot, RejectsAReferenceOfAnotherWorld) {
  const auto& c = gt::bending_case();
  // A reference with one particle fewer than the world.
  granbend::Configuration other = granbend::snapshot_configuration(c.after);
  for (auto* column : {&other.x, &other.y, &other.theta}) column->pop_back();
  ASSERT_NE(other.x.size(), c.after.particles.count());
  EXPECT_THROW(gr::make_snapshot(c.after, &c.boundary, nullptr, &other), std::invalid_argument);
}

TEST(Snapshot, IsACopy) {
  World w = gt::circle_cluster();
  const gr::Snapshot s = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  const Vec2 before = s.particles[1].position;
  const std::size_t contacts = s.contacts.size();
  w.particles.x[1] += 10.0;
  w.contacts.clear();
  EXPECT_EQ(s.particles[1].position, before);
  EXPECT_EQ(s.contacts.size(), contacts);
}

TEST(ColourMaps, EndsAndCentre) {
  EXPECT_EQ(gr::map_colour(gr::ColourMap::Viridis, 0.0), (gr::Rgb8{68, 1, 84}));
  EXPECT_EQ(gr::map_colour(gr::ColourMap::Viridis, 1.0), (gr::Rgb8{253, 231, 37}));
  EXPECT_EQ(gr::map_colour(gr::ColourMap::Viridis, -3.0), gr::map_colour(gr::ColourMap::Viridis, 0.0));
  EXPECT_EQ(gr::map_colour(gr::ColourMap::Viridis, std::nan("")), gr::map_colour(gr::ColourMap::Viridis, 0.0));
  EXPECT_EQ(gr::map_colour(gr::ColourMap::CoolWarm, gr::diverging_t(0.0, 1e-3)), (gr::Rgb8{221, 221, 221}));
  EXPECT_DOUBLE_EQ(gr::diverging_t(1e-3, 1e-3), 1.0);
  EXPECT_DOUBLE_EQ(gr::diverging_t(-5e-3, 1e-3), 0.0);
  // Viridis gets lighter monotonically (perceptually ordered).
  double last = -1.0;
  for (int k = 0; k <= 20; ++k) {
    const gr::Rgb8 c = gr::map_colour(gr::ColourMap::Viridis, k / 20.0);
    const double lum = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(lum, last);
    last = lum;
  }
}
