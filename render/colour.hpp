// Colours of the workbench's scenes: 8-bit RGB, the colour maps (viridis for magnitudes, a
// diverging cool-warm map for signed values, a light-to-dark red map for contact forces) and the
// fixed palette of roles and overlays. Pure functions, no VTK.
#pragma once

#include <cstdint>
#include <vector>

namespace granbend::render {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

enum class ColourMap {
  Viridis,   ///< perceptually uniform, dark blue (0) to yellow (1): magnitudes
  CoolWarm,  ///< Moreland's diverging map, blue (0), light grey (0.5), red (1): signed values
  Force,     ///< light orange (0) to dark red (1): contact forces over light particles
};

/// The colour of `t` in [0, 1] (clamped; NaN gives the colour of 0).
Rgb8 map_colour(ColourMap map, double t);

/// t for a signed value on a diverging map centred on 0: 0.5 + v / (2 range), clamped to [0, 1].
double diverging_t(double value, double range);

/// The q-quantile (q in [0, 1], nearest rank) of |v|; 0 for no values. The automatic range of a
/// signed field on a diverging map is its 95th percentile: a few outliers do not wash it out.
double percentile_abs(std::vector<double> values, double q);

/// The fixed colours of the scene (also used by the tests to find each overlay in a frame).
namespace palette {
inline constexpr Rgb8 background{255, 255, 255};
inline constexpr Rgb8 text{25, 25, 25};
inline constexpr Rgb8 particle_edge{95, 95, 95};
// Particle fills by role (light, so that the overlays read over them).
inline constexpr Rgb8 role_interior{205, 205, 205};
inline constexpr Rgb8 role_membrane{158, 202, 225};
inline constexpr Rgb8 role_side{253, 208, 162};
inline constexpr Rgb8 role_rve_interior{199, 233, 192};
inline constexpr Rgb8 role_rve_peripheral{120, 198, 121};
inline constexpr Rgb8 role_outside{222, 222, 222};
// Particle fills by shape kind.
inline constexpr Rgb8 shape_circle{166, 206, 227};
inline constexpr Rgb8 shape_oval{251, 180, 174};
inline constexpr Rgb8 shape_nobby{204, 235, 197};
// Overlays.
inline constexpr Rgb8 orientation{45, 45, 45};
inline constexpr Rgb8 sliding_contact{30, 144, 255};
inline constexpr Rgb8 rve_through_centres{0, 0, 0};
inline constexpr Rgb8 rve_encompassing{128, 40, 150};
inline constexpr Rgb8 flexible_chain{8, 60, 140};
inline constexpr Rgb8 periodic_cell{0, 139, 139};
inline constexpr Rgb8 increment_arrow{0, 100, 45};  // dark green: apart from the maps and the other lines
}  // namespace palette

}  // namespace granbend::render
