// Incremental fields for the increment-field layer (Snapshot::increment): a probe's increment
// from two configurations of the engine, or a field given per particle (the eigenmode of the
// tangent stiffness, engine/stiffness.hpp, whose scale is arbitrary). Copies only: the engine's
// state is read, never changed.
#pragma once

#include <string>
#include <vector>

#include "render/snapshot.hpp"

namespace granbend {
struct Cell;
struct StabilityMode;
}  // namespace granbend

namespace granbend::render {

/// The displacement from (x0, y0) to (x1, y1); in a periodic `cell`, to the nearest image (a
/// particle that wrapped has not moved a cell length).
Vec2 displacement_between(double x0, double y0, double x1, double y1, const Cell* cell);

/// current - reference per particle (same particle count, else std::invalid_argument); `cell`
/// (may be null) when the world is periodic.
IncrementField increment_between(const Configuration& reference, const Configuration& current, std::string label,
                                 const Cell* cell = nullptr);

/// A field given per particle (all three the same length, else std::invalid_argument).
IncrementField increment_from_vectors(const std::vector<double>& ux, const std::vector<double>& uy,
                                      const std::vector<double>& rotation, std::string label);

/// The label of a probe's increment.
inline constexpr const char* kProbeIncrementLabel = "probe increment";

/// The smallest stability mode of a state (engine/stiffness.hpp, smallest_stability_mode), labelled
/// with its eigenvalue ("mode, lambda = ...", "not converged" when the iteration did not).
IncrementField increment_of_mode(const StabilityMode& mode);

}  // namespace granbend::render
