#pragma once
// The paper's moduli (Kuhn & Chang, Tables 1-4, as transcribed in docs/reproduction.md): the
// reference markers of the live plots. K_theta: the paper reports it "typically less than
// 0.001", drawn as 0.
#include <cmath>
#include <cstddef>
#include <string_view>
#include <vector>

namespace granbend::gui {

struct PaperModuli {
  std::string_view shape;
  int particles;
  double strain;  // compressive eps_11 of the saved state
  double k_load, k_unload, k_mean, k_psi;
};

// Tables 1 and 3 (1024 particles, 0-15 %), Tables 2 and 4 (256 and 4096 particles, 1 %).
inline const std::vector<PaperModuli>& paper_moduli() {
  static const std::vector<PaperModuli> table{
      {"circle", 1024, 0.00, 0.855, 0.855, 0.855, 0.806}, {"circle", 1024, 0.01, 0.181, 0.425, 0.303, 0.547},
      {"circle", 1024, 0.02, 0.173, 0.335, 0.254, 0.398}, {"circle", 1024, 0.15, 0.003, 0.212, 0.107, 0.284},
      {"oval", 1024, 0.00, 1.550, 1.550, 1.550, 1.554},   {"oval", 1024, 0.01, 0.823, 1.067, 0.945, 1.215},
      {"oval", 1024, 0.02, 0.715, 0.695, 0.704, 0.756},   {"oval", 1024, 0.15, 0.057, 0.438, 0.248, 0.427},
      {"nobby", 1024, 0.00, 1.095, 1.095, 1.095, 1.035},  {"nobby", 1024, 0.01, 0.119, 0.958, 0.538, 0.720},
      {"nobby", 1024, 0.02, 0.052, 0.867, 0.459, 0.777},  {"nobby", 1024, 0.15, 0.046, 0.476, 0.261, 0.367},
      {"circle", 256, 0.01, 0.280, 0.542, 0.411, 0.675},  {"circle", 4096, 0.01, 0.107, 0.396, 0.252, 0.444},
      {"oval", 256, 0.01, 0.953, 1.072, 1.012, 1.334},    {"oval", 4096, 0.01, 0.585, 1.102, 0.843, 1.087},
      {"nobby", 256, 0.01, 0.117, 1.106, 0.612, 0.832},   {"nobby", 4096, 0.01, 0.110, 0.884, 0.497, 0.673},
  };
  return table;
}

/// The paper's rows for a shape, at the tabulated size nearest to `particles` (on a log scale):
/// 1024 has 0, 1, 2 and 15 %, 256 and 4096 only 1 %.
inline std::vector<PaperModuli> paper_moduli_for(std::string_view shape, std::size_t particles) {
  int best = 1024;
  double best_d = 1e300;
  for (int n : {256, 1024, 4096}) {
    const double d = std::abs(std::log(static_cast<double>(particles) / n));
    if (d < best_d) best_d = d, best = n;
  }
  std::vector<PaperModuli> out;
  for (const PaperModuli& m : paper_moduli())
    if (m.shape == shape && m.particles == best) out.push_back(m);
  return out;
}

}  // namespace granbend::gui
