// The RVE's measures on configurations whose answers are known exactly: the boundary average of
// the displacement gradient (divergence theorem, exact for a linear field with the trapezoid on
// each edge), the least-squares fits of the second displacement gradient and of the rotation
// gradient (exact for fields in their bases), and the least-squares slope with its standard
// error (textbook formulas on data with known residuals).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/packing.hpp"
#include "engine/probe.hpp"

using namespace granbend;

namespace {

// Particles at the corners and along the edges of the rectangle [-2, 3] x [-1, 1.5] (CCW), and a
// few inside; no contacts are needed by rve_kinematics.
struct Synthetic {
  World world;
  Rve rve;
  Configuration reference;
};

Synthetic rectangle_rve(Vec2 origin) {
  Synthetic s;
  s.world.cell.periodic = false;
  const int disk = add_shape(s.world, ShapeSpec{});
  const Vec2 boundary[] = {{-2, -1}, {0, -1}, {3, -1}, {3, 0.5}, {3, 1.5}, {1, 1.5}, {-2, 1.5}, {-2, 0}};
  const Vec2 inside[] = {{-1, 0}, {0.5, 0.2}, {2, -0.4}, {1.2, 1.0}, {-0.7, 0.9}};
  for (const Vec2& q : boundary) s.rve.peripheral.push_back(add_particle(s.world, disk, 0.5, q, 0.0));
  for (const Vec2& q : inside) s.rve.interior.push_back(add_particle(s.world, disk, 0.5, q, 0.0));
  s.rve.member.assign(s.world.particles.count(), true);
  s.rve.origin = origin;
  s.rve.area[0] = 5.0 * 2.5;  // the rectangle's area, W H
  s.reference = snapshot_configuration(s.world);
  return s;
}

// Moves every particle by u(X) and turns it by theta(X), X its reference position.
template <class U, class T>
void displace(Synthetic& s, U u, T theta) {
  Particles& p = s.world.particles;
  for (std::size_t k = 0; k < p.count(); ++k) {
    const Vec2 X(s.reference.x[k], s.reference.y[k]);
    const Vec2 d = u(X);
    p.x[k] = X.x() + d.x();
    p.y[k] = X.y() + d.y();
    p.theta[k] = s.reference.theta[k] + theta(X);
  }
}

}  // namespace

TEST(RveKinematics, BoundaryAverageOfALinearFieldIsItsGradient) {
  // (1/A) oint u_i n_j ds = <u_i,j> (divergence theorem); the trapezoid on each straight edge is
  // exact for a linear u, so every component comes back to round-off (measured <= 1e-17 on
  // gradients of 1e-3).
  Synthetic s = rectangle_rve({0.3, -0.2});
  Mat2 g;
  g << 2e-3, -7e-4, 5e-4, -1.5e-3;  // u_i,j (i row, j column): no symmetry, no zero
  const Vec2 a(1e-3, -2e-3);
  displace(s, [&](const Vec2& X) -> Vec2 { return a + g * X; }, [](const Vec2&) { return 0.0; });
  const RveKinematics k = rve_kinematics(s.reference, s.world, s.rve);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(k.displacement_gradient(i, j), g(i, j), 1e-16) << i << j;
}

TEST(RveKinematics, QuadraticFitRecoversTheSecondGradient) {
  // u_1 = a + b_j x_j + 1/2 c_jk x_j x_k about the RVE's origin is in the fit's basis: the least
  // squares reproduce c_12 = psi_112 exactly (measured error 8e-18); u_2 does not enter it.
  const Vec2 o(0.3, -0.2);
  Synthetic s = rectangle_rve(o);
  const double c11 = 4e-4, c12 = -9e-4, c22 = 6e-4;
  displace(s,
           [&](const Vec2& X) -> Vec2 {
             const Vec2 x = X - o;
             return {1e-3 + 2e-4 * x.x() - 3e-4 * x.y() + 0.5 * c11 * x.x() * x.x() + c12 * x.x() * x.y() +
                         0.5 * c22 * x.y() * x.y(),
                     5e-4 * x.x() * x.x()};
           },
           [](const Vec2&) { return 0.0; });
  const RveKinematics k = rve_kinematics(s.reference, s.world, s.rve);
  EXPECT_NEAR(k.psi_112, c12, 1e-16);
}

TEST(RveKinematics, LinearFitRecoversTheRotationGradient) {
  // theta = t0 + g_j x_j: theta_3,1 = g_1, theta_3,2 = g_2 exactly, and the mean rotation is the
  // members' mean (measured errors <= 3.3e-19).
  const Vec2 o(0.3, -0.2);
  Synthetic s = rectangle_rve(o);
  const double t0 = 2e-3, g1 = -7e-4, g2 = 3e-4;
  displace(s, [](const Vec2&) { return Vec2(0.0, 0.0); },
           [&](const Vec2& X) { return t0 + g1 * (X.x() - o.x()) + g2 * (X.y() - o.y()); });
  const RveKinematics k = rve_kinematics(s.reference, s.world, s.rve);
  EXPECT_NEAR(k.theta_31, g1, 3e-18);
  EXPECT_NEAR(k.theta_32, g2, 3e-18);
  double mean = 0.0;
  for (std::size_t q = 0; q < s.world.particles.count(); ++q) mean += s.world.particles.theta[q];
  mean /= static_cast<double>(s.world.particles.count());
  EXPECT_NEAR(k.rotation, mean, 1e-17);
}

TEST(FitLine, SlopeAndStandardErrorOfKnownResiduals) {
  // y = 2 + 3 x + r with residuals r orthogonal to 1 and x: the slope is 3 exactly and its
  // standard error sqrt(sum r^2 / (n - 2) / sum (x - mean)^2) = sqrt(4 / 3 / 10).
  const std::vector<double> x{0, 1, 2, 3, 4}, r{1, -1, 0, -1, 1};
  std::vector<double> y;
  for (std::size_t k = 0; k < x.size(); ++k) y.push_back(2.0 + 3.0 * x[k] + r[k]);
  const LineFit f = fit_line(x, y);
  EXPECT_NEAR(f.slope, 3.0, 1e-15);
  EXPECT_NEAR(f.stderr_slope, std::sqrt(4.0 / 3.0 / 10.0), 1e-15);
  EXPECT_TRUE(std::isnan(fit_line({0, 1}, {0, 1}).slope));  // fewer than 3 points
}

TEST(SizeDistribution, MeanIsExactlyD) {
  // s = min + (max - min) u^q, q = (max - min) / (1 - min) - 1: its mean over u in [0, 1) is
  // min + (max - min) / (q + 1) = 1 (D), for the paper's 0.56-1.7 (q = 1.591) and another range.
  for (const SizeDistribution d : {SizeDistribution{0.56, 1.7}, SizeDistribution{0.8, 1.3}}) {
    EXPECT_NEAR(d.exponent(), (d.max - d.min) / (1.0 - d.min) - 1.0, 1e-15);
    EXPECT_EQ(d.sample(0.0), d.min);
    EXPECT_NEAR(d.sample(1.0), d.max, 1e-15);
    // Midpoint rule on 1e5 points; its error for u^q (q > 1) is below 1e-9.
    double mean = 0.0;
    const int n = 100000;
    for (int k = 0; k < n; ++k) mean += d.sample((k + 0.5) / n);
    EXPECT_NEAR(mean / n, 1.0, 1e-9);
  }
  EXPECT_NEAR(SizeDistribution{}.exponent(), 1.5909090909090908, 1e-15);
}
