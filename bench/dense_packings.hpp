#pragma once
// Dense, relaxed periodic packings for the benchmarks, reproducible and cached.
//
// The base packing has 1024 particles: make_isotropic_packing with count 1024,
// seed 1, pressure 1e-3 and relax.force_ratio 1e-3 under the default
// WorldParams (kn = kt = 1, mu = 0.5, local damping 0.7, dt factor 0.1). It is
// generated once per shape and kept as a granbend state file in the cache
// directory: $GRANBEND_BENCH_CACHE if set, else <build dir>/bench_cache.
// Larger packings (4096, 16384, ... = 1024 k^2) tile the periodic base k x k
// times, so every tile is an exact copy, tangential spring history included.
#include <cstddef>
#include <iosfwd>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/packing.hpp"
#include "engine/shape_spec.hpp"
#include "engine/world.hpp"

namespace granbend::bench {

inline constexpr std::size_t kBasePackingCount = 1024;

// The spec used for each shape name: the defaults of ShapeLibrary, so that an
// exported CSV re-imports to the same shapes.
ShapeSpec bench_shape_spec(ShapeKind kind);
// Parses "circle", "oval", "nobby"; throws std::invalid_argument otherwise.
ShapeKind parse_bench_shape(const std::string& name);

// The packing protocol of the base packing and of the paper presets (pressure 1e-3, force ratio
// 1e-3; app/experiment.cpp), for `count` particles of a shape and a seed.
PackingParams packing_params(ShapeKind kind, std::size_t count, std::uint64_t seed);

std::string cache_dir();
std::string base_cache_path(ShapeKind kind);

// The 1024-particle base packing: loaded from the cache, or generated (about
// 15 s for circles, a minute for nobbies) and saved. `log` gets one line per
// event (loaded / generated, with the packing report); may be null.
World base_packing(ShapeKind kind, std::ostream* log = nullptr);

// The periodic world tiled tiles_x x tiles_y times: particles copied with
// offsets (k lx, l ly), velocities copied, the cell enlarged, and the pair list
// seeded with the copied contact history (the next rebuild carries it over).
// Particle index of copy (k, l) of p: (l * tiles_x + k) * n + p.
World tile_periodic(const World& base, int tiles_x, int tiles_y);

// The same world with its particles renumbered: new particle k is old
// particle order[k] (a permutation); the contact history follows.
World reorder_particles(const World& world, const std::vector<std::uint32_t>& order);
// A spatially coherent numbering (row-major bins about half the interaction
// range wide, as LAMMPS's atom sorting), for diagnostics: the generator's
// numbering is random in space (particles are placed largest first).
std::vector<std::uint32_t> spatial_order(const World& world);

// n must be 1024 k^2 (1024, 4096, 16384, ...). The returned world has
// params = `params`, dt from update_time_step, a static cell, zero time and
// step count, and a fresh profile; its pair list is not yet built.
World dense_packing(ShapeKind kind, std::size_t n, const WorldParams& params = {}, std::ostream* log = nullptr);

}  // namespace granbend::bench
