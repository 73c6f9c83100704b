#pragma once
// A portable, seedable random stream: std::mt19937_64 is specified bit for bit
// by the standard; the uniform draw is done here (the standard distributions
// may differ between library versions), so a seed gives the same assembly
// everywhere.
#include <cstdint>
#include <random>

namespace granbend {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace granbend
