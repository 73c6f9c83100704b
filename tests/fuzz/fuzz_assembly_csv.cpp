// libFuzzer target: the assembly CSV importer (engine/assembly_csv.hpp), then
// a few steps of the imported world. Input is either rejected with an
// InputError, or imports into a world that steps or reports a blow-up
// (NumericalBlowup, or invalid_argument for a cell too small for its
// particles); never a crash, UB, a hang, or non-finite state without a report.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/assembly_csv.hpp"
#include "engine/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  granbend::World world;
  try {
    world = granbend::parse_assembly_csv(text, "fuzz.csv", granbend::WorldParams{});
  } catch (const granbend::InputError&) {
    return 0;
  }
  if (world.particles.count() == 0 || !(world.dt > 0.0) || !std::isfinite(world.dt)) std::abort();
  if (world.particles.count() > 64) return 0;  // keep each input fast
  try {
    for (int s = 0; s < 3; ++s) granbend::step(world);
  } catch (const granbend::NumericalBlowup&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;  // periodic cell smaller than the interaction range: reported, not a crash
  }
  const granbend::Particles& p = world.particles;
  for (std::size_t i = 0; i < p.count(); ++i)
    if (!std::isfinite(p.x[i] + p.y[i] + p.vx[i] + p.vy[i] + p.w[i] + p.theta[i])) std::abort();
  return 0;
}
