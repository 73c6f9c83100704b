#include "stress.hpp"

namespace granbend {

Mat2 cell_stress(const World& world) {
  Mat2 sum = Mat2::Zero();
  for (const Contact& c : world.contacts) {
    const Vec2 f_on_i = -c.force_on_j();  // force on p = i by q = j
    sum += c.branch * f_on_i.transpose();   // l_j f_i
  }
  return sum / world.cell.area();
}

}  // namespace granbend
