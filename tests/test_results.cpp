// The results assembly (app/experiment.cpp): ensemble statistics of hand-made member records
// against their textbook values (mean, standard error of the mean from the sample variance), the
// flags kept out of the means, the variants and measures under their keys, the paper's tables;
// and one real member's probe record against its own stresses (Eqs. 9-11 evaluated on the
// record's before/after values).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include "app/experiment.hpp"
#include "app/preset.hpp"

using namespace granbend;
using json = nlohmann::json;

namespace {

// A probe record with the given moduli for both variants (encompassing = through-centres + 10).
json probe(const std::string& kind, double k, bool flagged = false) {
  json variants;
  for (const char* v : {"through_centers", "encompassing"}) {
    const double off = std::string(v) == "encompassing" ? 10.0 : 0.0;
    json m;
    // The contact sums' moduli 0.05 below the boundary sums'.
    if (kind == "bending") {
      m["K_psi"] = {{"imposed", k + off}, {"measured", k + off + 0.5}};
      m["K_theta"] = {{"imposed", 0.01 * k + off}, {"measured", 0.01 * k + off}};
      m["K_mu"] = {{"imposed", 0.02 * k + off}, {"measured", 0.02 * k + off}};
      m["contact_sum"]["K_psi"] = {{"imposed", k + off - 0.05}, {"measured", k + off + 0.45}};
    } else {
      m["K_eps"] = {{"imposed", k + off}, {"measured", k + off + 0.5}};
      m["contact_sum"]["K_eps"] = {{"imposed", k + off - 0.05}, {"measured", k + off + 0.45}};
    }
    variants[v] = m;
  }
  json p{{"kind", kind}, {"variants", variants}, {"flags", flagged ? json::array({"kinetic"}) : json::array()}};
  if (kind == "bending") {
    p["d_psi_112"] = 2e-4;
    p["kinematics"] = {{"theta_31", -1.8e-4}};
  }
  return p;
}

json member(int seed, double load, double unload, double bend, bool flag_bend = false) {
  json probes{{"compression", probe("compression", load)},
              {"extension", probe("extension", unload)},
              {"bending", probe("bending", bend, flag_bend)}};
  // The null probe's drift, as the K_eps and K_psi it would fake (a control, never flagged).
  json null_probe = probe("compression", 0.001 * seed, true);
  for (const char* v : {"through_centers", "encompassing"})
    null_probe["variants"][v]["K_psi"] = {{"imposed", -0.002 * seed}, {"measured", 0.0}};
  probes["null"] = null_probe;
  return {{"seed", seed}, {"wall_seconds", 1.0}, {"states", json::array({{{"strain", 0.01}, {"flexible", {{"probes", probes}}}}})}};
}

// Sample mean and standard error of the mean, sqrt(s^2 / n) with s^2 = sum (x - mean)^2 / (n - 1).
std::pair<double, double> mean_stderr(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}

}  // namespace

TEST(Results, EnsembleStatisticsAreMeanAndStandardError) {
  const json members = json::array({member(1, 0.40, 0.90, 0.70), member(2, 0.50, 1.00, 0.80, true),
                                    member(3, 0.60, 1.30, 1.20), member(4, 0.30, 0.80, 0.50)});
  const json r = aggregate_members(members);
  const json& m = r["moduli"];
  auto expect_stat = [&](const char* key, const std::vector<double>& values, int flagged) {
    const auto [mean, se] = mean_stderr(values);
    EXPECT_NEAR(m[key]["mean"].get<double>(), mean, 1e-12) << key;
    EXPECT_NEAR(m[key]["stderr"].get<double>(), se, 1e-12) << key;
    EXPECT_EQ(m[key]["n"].get<int>(), static_cast<int>(values.size())) << key;
    EXPECT_EQ(m[key]["flagged"].get<int>(), flagged) << key;
  };
  expect_stat("K_eps_load", {0.40, 0.50, 0.60, 0.30}, 0);
  expect_stat("K_eps_unload", {0.90, 1.00, 1.30, 0.80}, 0);
  // (load + unload) / 2: with the same members in both, the members' own averages
  expect_stat("K_eps_mean", {0.65, 0.75, 0.95, 0.55}, 0);
  expect_stat("K_eps_load@measured", {0.90, 1.00, 1.10, 0.80}, 0);
  expect_stat("K_eps_load@encompassing", {10.40, 10.50, 10.60, 10.30}, 0);
  // Member 2's bending probe is flagged: counted, not averaged.
  expect_stat("K_psi", {0.70, 1.20, 0.50}, 1);
  expect_stat("K_psi@encompassing@measured", {11.20, 11.70, 11.00}, 1);
  expect_stat("K_theta", {0.007, 0.012, 0.005}, 1);
  expect_stat("K_mu", {0.014, 0.024, 0.010}, 1);
  expect_stat("theta_31_over_minus_psi", {0.9, 0.9, 0.9}, 1);  // -(-1.8e-4) / 2e-4
  expect_stat("K_eps_load@contact", {0.35, 0.45, 0.55, 0.25}, 0);
  expect_stat("K_eps_unload@encompassing@contact", {10.85, 10.95, 11.25, 10.75}, 0);
  expect_stat("K_eps_mean@measured@contact", {1.1, 1.2, 1.4, 1.0}, 0);
  expect_stat("K_psi@contact", {0.65, 1.15, 0.45}, 1);
  expect_stat("K_eps_drift", {0.001, 0.002, 0.003, 0.004}, 0);
  expect_stat("K_psi_drift", {-0.002, -0.004, -0.006, -0.008}, 0);
  EXPECT_EQ(r["members_finished"].get<int>(), 4);
}

// The mean K_eps is the paper's half sum of the loading and unloading means (its Table 3's column),
// each over its own trusted members: a member whose extension is flagged still counts in the loading
// mean. The standard error carries the two means' covariance over the members trusted in both.
TEST(Results, MeanKepsIsHalfTheSumOfTheTwoMeans) {
  json members = json::array({member(1, 0.40, 0.90, 0.70), member(2, 0.50, 1.00, 0.80), member(3, 0.60, 1.30, 1.20),
                              member(4, 0.30, 0.80, 0.50), member(5, 0.45, 1.10, 0.90)});
  auto flag = [&](std::size_t k, const char* kind) {
    members[k]["states"][0]["flexible"]["probes"][kind]["flags"] = json::array({"sum_mismatch"});
  };
  flag(1, "compression");
  flag(2, "extension");
  const json m = aggregate_members(members)["moduli"]["K_eps_mean"];
  const auto [ml, sl] = mean_stderr({0.40, 0.60, 0.30, 0.45});
  const auto [mu, su] = mean_stderr({0.90, 1.00, 0.80, 1.10});
  // Members 1, 4 and 5 are trusted in both: their sample covariance.
  const double cl = (0.40 + 0.30 + 0.45) / 3.0, cu = (0.90 + 0.80 + 1.10) / 3.0;
  const double s_lu = ((0.40 - cl) * (0.90 - cu) + (0.30 - cl) * (0.80 - cu) + (0.45 - cl) * (1.10 - cu)) / 2.0;
  const double var = (sl * sl + su * su + 2.0 * s_lu * 3.0 / (4.0 * 4.0)) / 4.0;
  EXPECT_NEAR(m["mean"].get<double>(), 0.5 * (ml + mu), 1e-12);
  EXPECT_NEAR(m["stderr"].get<double>(), std::sqrt(var), 1e-12);
  EXPECT_EQ(m["n_load"].get<int>(), 4);
  EXPECT_EQ(m["n_unload"].get<int>(), 4);
  EXPECT_EQ(m["n_both"].get<int>(), 3);
  EXPECT_EQ(m["n"].get<int>(), 4);
  EXPECT_EQ(m["flagged"].get<int>(), 2);
  // (the mean of the three members' own averages, the former estimator, is another number)
  EXPECT_GT(std::abs(m["mean"].get<double>() - (0.65 + 0.55 + 0.775) / 3.0), 1e-2);
}

TEST(Results, TablesHaveThePapersColumns) {
  json r = aggregate_members(json::array({member(1, 0.40, 0.90, 0.70), member(2, 0.60, 1.30, 1.20)}));
  r["shape"] = "circle";
  r["particles"] = 256;
  // Table 3: K_eps_mean, K_psi, K_theta with their standard errors (4 and 2 significant digits).
  std::istringstream t3(table_kpsi_csv(r));
  std::string header, row;
  std::getline(t3, header);
  std::getline(t3, row);
  EXPECT_EQ(header, "shape,particles,strain_percent,K_eps_mean,K_eps_mean_stderr,K_psi,K_psi_stderr,K_theta,K_theta_stderr,n");
  // K_eps_mean: 0.65, 0.95 -> 0.8 +- 0.15; K_psi 0.7, 1.2 -> 0.95 +- 0.25; K_theta 0.007, 0.012 -> 0.0095 +- 0.0025.
  EXPECT_EQ(row, "circle,256,1,0.8,0.15,0.95,0.25,0.0095,0.0025,2");
  std::istringstream t1(table_keps_csv(r));
  std::getline(t1, header);
  std::getline(t1, row);
  EXPECT_EQ(row, "circle,256,1,0.5,0.1,1.1,0.2,2");
}

TEST(Results, ProbeRecordAgreesWithItsOwnStresses) {
  // One member (60 circles, relaxed bending probe at 0 %): the record's moduli are Eqs. 10-12 of its
  // own before/after boundary sums, d_psi, and the RVE's area and I22 (k = 1):
  //   K_psi = 2 d sigma_121 / d psi A / I22,  K_theta = d T_13 / (-d psi) A / I22,
  //   K_mu = d mu_13 / (-d psi) A / I22;  and theta_31 / -psi, psi_112 / psi its two ratios.
  const Preset preset = parse_preset(R"({"name": "record", "seed": 3, "ensemble": 1,
      "assembly": {"shape": "circle", "count": 60, "pressure": 0.001}, "relax": {"force_ratio": 1e-3},
      "biaxial": {"strain_rate": 5e-5, "save_strains": [0.0]},
      "probes": {"enabled": true, "kinds": ["bending"], "ramp_steps": 500, "relax": {"force_ratio": 1e-5, "moment_ratio": 1e-5}},
      "output": {"export_csv": false, "save_states": false}})", "record.json");
  const std::filesystem::path out = std::filesystem::temp_directory_path() / ("granbend_record_" + std::to_string(::getpid()));
  std::filesystem::create_directories(out);
  const json m = run_member(preset, 3, out.string(), [](const std::string&) {});
  std::filesystem::remove_all(out);
  const json& state = m["states"][0]["flexible"];
  const json& r = state["probes"]["bending"];
  const double d_psi = r["d_psi_112"].get<double>();
  ASSERT_GT(d_psi, 0.0);
  for (const char* v : {"through_centers", "encompassing"}) {
    SCOPED_TRACE(v);
    const json &before = r["variants"][v]["before"], &after = r["variants"][v]["after"];
    const double a_over_i = state["rve"]["area"][v].get<double>() / state["rve"]["I22"][v].get<double>();
    auto change = [&](const char* key) { return after[key].get<double>() - before[key].get<double>(); };
    const double k_psi = 2.0 * change("sigma_121") / d_psi * a_over_i;
    EXPECT_NEAR(r["variants"][v]["K_psi"]["imposed"].get<double>(), k_psi, 1e-12 * std::abs(k_psi));
    const double k_mu = change("mu_13") / -d_psi * a_over_i;
    EXPECT_NEAR(r["variants"][v]["K_mu"]["imposed"].get<double>(), k_mu, 1e-12 * std::abs(k_mu));
    if (std::string(v) == "through_centers") {
      const double k_theta = change("T_13") / -d_psi * a_over_i;
      EXPECT_NEAR(r["variants"][v]["K_theta"]["imposed"].get<double>(), k_theta, 1e-9 * std::abs(k_mu));
      EXPECT_GT(std::abs(k_theta), 0.0);
    }
  }
  EXPECT_NEAR(r["rotation_ratio"].get<double>(), r["kinematics"]["theta_31"].get<double>() / -d_psi, 1e-12);
  EXPECT_NEAR(r["strain_ratio"].get<double>(), r["kinematics"]["psi_112"].get<double>() / d_psi, 1e-12);
}
