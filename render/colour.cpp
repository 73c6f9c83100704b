#include "render/colour.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

namespace granbend::render {

namespace {

// Control points, evenly spaced in t, interpolated linearly in RGB.
constexpr std::array<Rgb8, 11> kViridis{{
    {68, 1, 84}, {72, 35, 116}, {64, 67, 135}, {52, 94, 141}, {41, 120, 142}, {32, 144, 140},
    {34, 167, 132}, {68, 190, 112}, {121, 209, 81}, {189, 222, 38}, {253, 231, 37}}};
// Moreland (2009), "Diverging color maps for scientific visualization", cool to warm.
constexpr std::array<Rgb8, 9> kCoolWarm{{
    {59, 76, 192}, {98, 130, 234}, {141, 176, 254}, {184, 208, 249}, {221, 221, 221},
    {245, 196, 173}, {244, 154, 123}, {222, 96, 77}, {180, 4, 38}}};
// ColorBrewer OrRd from its fourth class on: visible over light fills at the weak end.
constexpr std::array<Rgb8, 6> kForce{{
    {253, 187, 132}, {252, 141, 89}, {239, 101, 72}, {215, 48, 31}, {179, 0, 0}, {110, 0, 0}}};

Rgb8 interpolate(std::span<const Rgb8> table, double t) {
  if (!(t > 0.0)) return table.front();
  if (t >= 1.0) return table.back();
  const double x = t * static_cast<double>(table.size() - 1);
  const auto k = static_cast<std::size_t>(x);
  const double f = x - static_cast<double>(k);
  const Rgb8 a = table[k], b = table[std::min(k + 1, table.size() - 1)];
  auto mix = [f](std::uint8_t u, std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(u + f * (static_cast<double>(v) - u)));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

}  // namespace

Rgb8 map_colour(ColourMap map, double t) {
  switch (map) {
    case ColourMap::Viridis: return interpolate(kViridis, t);
    case ColourMap::CoolWarm: return interpolate(kCoolWarm, t);
    case ColourMap::Force: return interpolate(kForce, t);
  }
  return {};
}

double diverging_t(double value, double range) {
  if (!(range > 0.0) || !std::isfinite(value)) return 0.5;
  return std::clamp(0.5 + value / (2.0 * range), 0.0, 1.0);
}

double percentile_abs(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  for (double& x : v) x = std::abs(x);
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace granbend::render
