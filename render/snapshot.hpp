// An immutable picture of the engine's state for drawing and export: everything a frame needs,
// copied out of a World (and optionally its flexible boundary, RVE and a reference
// configuration), so that the engine can keep stepping while the copy is drawn or written.
// No VTK here.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/shape.hpp"
#include "engine/vec2.hpp"

namespace granbend {
struct World;
struct FlexibleBoundary;
struct Rve;
struct Configuration;
}  // namespace granbend

namespace granbend::render {

/// What a particle is for. The first three mirror engine ParticleRole (flexible boundary: interior,
/// membrane = top/bottom chain, side = left/right chain); with an RVE, the RVE's members are
/// RveInterior (interior and rattlers) or RvePeripheral, and the particles outside it that are not
/// on the flexible boundary are Outside. A periodic world without a boundary is all Interior.
enum class Role : std::uint8_t { Interior = 0, Membrane = 1, Side = 2, RveInterior = 3, RvePeripheral = 4, Outside = 5 };
inline constexpr int kRoleCount = 6;
std::string_view to_string(Role role);

/// A shape template's outline at unit size (equivalent diameter 1), body frame, CCW, with its
/// triangulation (indices into `polygon`) and the distance from the centroid to the outline along
/// the body x axis (the orientation mark's length). One per World::shapes entry.
struct OutlineTemplate {
  ShapeKind kind = ShapeKind::Circle;
  std::vector<Vec2> polygon;
  std::vector<std::uint32_t> triangles;  // 3 indices per triangle
  double x_reach = 0.5;
};

struct SnapshotParticle {
  std::uint32_t id = 0;           ///< index in the World
  std::uint16_t shape = 0;        ///< index into Snapshot::templates (= World::shapes)
  ShapeKind kind = ShapeKind::Circle;
  double size = 1.0;              ///< equivalent diameter
  Vec2 position = Vec2::Zero();
  double angle = 0.0;
  Vec2 velocity = Vec2::Zero();   ///< non-affine part in a deforming periodic cell (engine convention)
  double spin = 0.0;
  Role role = Role::Interior;
  double rotation = 0.0;          ///< angle - reference angle (0 without a reference)
  double displacement = 0.0;      ///< |position - reference position| (0 without a reference)
  int coordination = 0;           ///< number of contacts
  double mobilised_friction = 0.0;  ///< max over its contacts of |ft| / (mu fn), in [0, 1]
  std::uint32_t outline_begin = 0, outline_count = 0;  ///< into Snapshot::outline_points
};

struct SnapshotContact {
  std::uint32_t i = 0, j = 0;     ///< particles (World indices = Snapshot::particles indices)
  Vec2 a = Vec2::Zero();          ///< centre of i
  Vec2 b = Vec2::Zero();          ///< centre of j's image in i's frame (a + branch)
  Vec2 point = Vec2::Zero();      ///< contact point, in i's frame
  Vec2 normal = Vec2::Zero();     ///< unit, from i towards j
  double fn = 0.0, ft = 0.0;      ///< normal force (>= 0) and tangential force on j along perp(normal)
  bool sliding = false;           ///< at a positive Coulomb limit (mu fn > 0 reached; never without friction)
  /// Drawn through the contact point (a -> point -> b): a nobby's centre-to-centre line can run
  /// outside both bodies. Straight a -> b for convex pairs.
  bool via_point = false;
  /// centre of j - b: non-zero when the contact crosses a periodic cell edge (j is drawn at its
  /// own centre with the contact's other half, point + image_offset).
  Vec2 image_offset = Vec2::Zero();
  bool wrapped() const { return image_offset.squaredNorm() > 0.0; }
  Vec2 normal_force() const { return fn * normal; }
  Vec2 tangential_force() const { return ft * perp(normal); }
};

/// Text shown over the frame. Unset fields are left out.
struct SnapshotText {
  std::string preset;                  ///< e.g. the preset file's name
  std::string stage;                   ///< e.g. "packing", "relax", "bending probe"
  std::optional<double> strain;        ///< the stage's strain measure
  std::optional<std::uint64_t> step;   ///< defaults to World::step_count in make_snapshot
};

/// A per-particle incremental field, drawn by the increment-field layer: the increment of a probe
/// (current minus its start) or a mode of the assembly's stiffness matrix (explicit vectors,
/// arbitrary scale). render/increment_field.hpp makes one.
struct IncrementField {
  std::string label;               ///< what it is, for the key: "probe increment", "stability mode ..."
  std::vector<Vec2> displacement;  ///< (du_x, du_y) per particle, in Snapshot::particles order
  std::vector<double> rotation;    ///< d theta per particle [rad]
  std::size_t count() const { return displacement.size(); }
};

struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return !(x1 > x0) || !(y1 > y0); }
};

struct Snapshot {
  std::vector<OutlineTemplate> templates;
  std::vector<SnapshotParticle> particles;
  std::vector<Vec2> outline_points;  ///< all particles' outlines (world frame), particle by particle
  std::vector<SnapshotContact> contacts;

  bool has_flexible_boundary = false;
  std::vector<Vec2> flexible_chain;  ///< peripheral centres, CCW (closed: the last joins the first)
  bool has_rve = false;
  std::vector<Vec2> rve_through_centres;  ///< through the RVE's peripheral centres, CCW (closed)
  std::vector<Vec2> rve_encompassing;     ///< through its contacts with outside particles (closed)
  bool has_reference = false;
  /// An incremental field to draw (none: the layer is not built); make_snapshot() leaves it empty.
  std::optional<IncrementField> increment;
  bool periodic = false;
  Box cell;  ///< the periodic cell [0, lx] x [0, ly] when periodic

  double friction = 0.0;     ///< mu of the contact law
  double time = 0.0;
  std::uint64_t step = 0;
  SnapshotText text;         ///< with `step` filled in

  Box bounds;                ///< of all outlines (and the periodic cell)
  double mean_size = 0.0;    ///< number-mean equivalent diameter
  double mean_fn = 0.0;      ///< mean normal force over the contacts with fn > 0
  double max_fn = 0.0;

  std::size_t count() const { return particles.size(); }
  /// The outline of particle k (outline_count points starting at outline_begin).
  const Vec2* outline(std::size_t k) const { return outline_points.data() + particles[k].outline_begin; }
};

/// The unit-size outline of a template, sampled with `points_per_radian` (engine outline_polygon)
/// and triangulated (ear clipping; nobbies are not convex).
OutlineTemplate make_outline_template(const ShapeTemplate& shape, double points_per_radian = 8.0);

/// An outline sampling for frames whose smaller side is `frame_pixels` showing the whole
/// assembly: the fewest points for which a mean-size particle's outline stays within 0.35 px of
/// the true arc (chord sagitta), within [kMinPointsPerRadian, 8] points per radian (8: the
/// default, smooth at any zoom). A 4096-particle assembly at 1024 px gets about 1.4 (9 points
/// per circle), at 685 px the floor (8 points); llvmpipe's frame time is per triangle and segment.
inline constexpr double kMinPointsPerRadian = 1.25;
double outline_points_per_radian_for(const World& world, int frame_pixels);

/// Copies the state for drawing. `boundary` (flexible boundary: roles, chain), `rve` (roles, both
/// boundary polygons) and `reference` (rotation and displacement since it; same particle count
/// as the world, else std::invalid_argument) may be null. Outlines are computed once per template
/// and placed per particle (size, angle, position).
Snapshot make_snapshot(const World& world, const FlexibleBoundary* boundary, const Rve* rve,
                       const Configuration* reference, SnapshotText text = {},
                       double outline_points_per_radian = 8.0);

}  // namespace granbend::render
