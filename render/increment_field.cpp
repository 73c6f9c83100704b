#include "render/increment_field.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/cell.hpp"
#include "engine/rve.hpp"
#include "engine/stiffness.hpp"
#include "render/text_metrics.hpp"

namespace granbend::render {

Vec2 displacement_between(double x0, double y0, double x1, double y1, const Cell* cell) {
  double dx = x1 - x0, dy = y1 - y0;
  if (cell != nullptr && cell->periodic) {
    dx -= cell->lx * std::round(dx / cell->lx);
    dy -= cell->ly * std::round(dy / cell->ly);
  }
  return {dx, dy};
}

IncrementField increment_between(const Configuration& reference, const Configuration& current, std::string label,
                                 const Cell* cell) {
  const std::size_t n = current.x.size();
  if (current.y.size() != n || current.theta.size() != n || reference.x.size() != n || reference.y.size() != n ||
      reference.theta.size() != n) {
    throw std::invalid_argument("increment_between: the reference has " + std::to_string(reference.x.size()) +
                                " particles, the current configuration " + std::to_string(n));
  }
  IncrementField f;
  f.label = std::move(label);
  f.displacement.reserve(n);
  f.rotation.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    f.displacement.push_back(displacement_between(reference.x[k], reference.y[k], current.x[k], current.y[k], cell));
    f.rotation.push_back(current.theta[k] - reference.theta[k]);
  }
  return f;
}

IncrementField increment_from_vectors(const std::vector<double>& ux, const std::vector<double>& uy,
                                      const std::vector<double>& rotation, std::string label) {
  if (uy.size() != ux.size() || rotation.size() != ux.size()) {
    throw std::invalid_argument("increment_from_vectors: ux, uy and rotation have " + std::to_string(ux.size()) + ", " +
                                std::to_string(uy.size()) + " and " + std::to_string(rotation.size()) + " values");
  }
  IncrementField f;
  f.label = std::move(label);
  f.displacement.reserve(ux.size());
  for (std::size_t k = 0; k < ux.size(); ++k) f.displacement.emplace_back(ux[k], uy[k]);
  f.rotation = rotation;
  return f;
}

IncrementField increment_of_mode(const StabilityMode& mode) {
  // The eigenvalue of K_sym over kn (engine/stiffness.hpp), Kuhn & Chang's stability measure;
  // spelled out: VTK's embedded Arial has no Greek glyphs (a lambda came out as a blank).
  std::string label = "mode, lambda = " + format_number(mode.eigenvalue);
  if (!mode.converged) label += " (not converged)";
  return increment_from_vectors(mode.ux, mode.uy, mode.rotation, std::move(label));
}

}  // namespace granbend::render
