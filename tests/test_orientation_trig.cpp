// The orientations' cosine and sine (engine/orientation_trig.hpp) against the exact values (long
// double's cosl and sinl, 64 bits), and the same bits however many the loop computes at once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "engine/orientation_trig.hpp"

using namespace granbend;

namespace {
// |got - exact| in units of the last place of the double nearest the exact value.
double ulps(double got, long double exact) {
  const double nearest = static_cast<double>(exact);
  const double ulp = std::nextafter(std::abs(nearest), std::numeric_limits<double>::infinity()) - std::abs(nearest);
  return static_cast<double>(std::abs(static_cast<long double>(got) - exact)) / ulp;
}

std::vector<double> sample_angles() {
  std::mt19937_64 rng(12);
  std::vector<double> theta;
  for (double range : {0.8, 4.0, 1e3, 8e5})  // (the last up to the reduction's limit)
    for (int k = 0; k < 40000; ++k) theta.push_back(std::uniform_real_distribution<double>(-range, range)(rng));
  // Next to multiples of pi/2, where the reduction cancels: cos(pi/2) is 6.1e-17, not 0.
  for (int m = -2000; m <= 2000; ++m)
    for (double d : {-1e-9, 0.0, 1e-9}) theta.push_back(std::nextafter(m * (M_PI / 2.0) + d, 0.0));
  return theta;
}
}  // namespace

// fdlibm's kernels with the reduction's tail stay below 1 ulp (measured: 0.78 at most on this
// sample, as on 2e6 angles; libm 0.52). The bound is that, with 3 % to spare.
TEST(OrientationTrig, WithinOneUlpOfTheExactValues) {
  const std::vector<double> theta = sample_angles();
  std::vector<double> cs(theta.size()), sn(theta.size());
  orientation_cos_sin(theta.size(), theta.data(), cs.data(), sn.data());
  double worst_cos = 0.0, worst_sin = 0.0;
  for (std::size_t k = 0; k < theta.size(); ++k) {
    worst_cos = std::max(worst_cos, ulps(cs[k], cosl(static_cast<long double>(theta[k]))));
    worst_sin = std::max(worst_sin, ulps(sn[k], sinl(static_cast<long double>(theta[k]))));
  }
  EXPECT_LT(worst_cos, 0.8);
  EXPECT_LT(worst_sin, 0.8);
}

// The vector loop and its scalar remainder (one angle at a time) give the same bits, so a
// processor without AVX2 (the default clone) gives them too: plain additions and multiplications.
TEST(OrientationTrig, OneAtATimeGivesTheLoopsBits) {
  const std::vector<double> theta = sample_angles();
  std::vector<double> cs(theta.size()), sn(theta.size());
  orientation_cos_sin(theta.size(), theta.data(), cs.data(), sn.data());
  for (std::size_t k = 0; k < theta.size(); k += 7) {
    double c1, s1;
    orientation_cos_sin(1, &theta[k], &c1, &s1);
    ASSERT_EQ(std::memcmp(&c1, &cs[k], sizeof c1), 0) << theta[k];
    ASSERT_EQ(std::memcmp(&s1, &sn[k], sizeof s1), 0) << theta[k];
  }
}

// Signed zeros, beyond the reduction's limit (std::cos and std::sin, bit for bit), and non-finite
// orientations (NaN, as libm gives; check_state then reports the particle).
TEST(OrientationTrig, ZerosLargeAnglesAndNonFinite) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double theta[] = {0.0, -0.0, kLargestReduced * 1.5, -1e7, 1e300, inf, -inf, nan};
  constexpr std::size_t n = sizeof theta / sizeof theta[0];
  double cs[n], sn[n];
  orientation_cos_sin(n, theta, cs, sn);
  EXPECT_EQ(cs[0], 1.0);
  EXPECT_EQ(cs[1], 1.0);
  EXPECT_FALSE(std::signbit(sn[0]));
  EXPECT_TRUE(std::signbit(sn[1]));  // sin(-0) = -0
  EXPECT_EQ(sn[1], 0.0);
  for (std::size_t k = 2; k < 5; ++k) {
    EXPECT_EQ(cs[k], std::cos(theta[k])) << theta[k];
    EXPECT_EQ(sn[k], std::sin(theta[k])) << theta[k];
  }
  for (std::size_t k = 5; k < n; ++k) {
    EXPECT_TRUE(std::isnan(cs[k])) << theta[k];
    EXPECT_TRUE(std::isnan(sn[k])) << theta[k];
  }
}
