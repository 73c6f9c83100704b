#include "probe.hpp"
#include "stiffness.hpp"

#include "stress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace granbend {

const char* to_string(ProbeKind kind) {
  switch (kind) {
    case ProbeKind::Compression: return "compression";
    case ProbeKind::Extension: return "extension";
    case ProbeKind::Bending: return "bending";
    case ProbeKind::Null: return "null";
  }
  return "?";
}

const char* to_string(ProbeStyle style) {
  switch (style) {
    case ProbeStyle::Relaxed: return "relaxed";
    case ProbeStyle::Continued: return "continued";
    case ProbeStyle::Stiffness: return "stiffness";
  }
  return "?";
}

double ProbeResult::max_mismatch() const { return std::max(after[0].max_mismatch(), after[1].max_mismatch()); }

RelaxResult relax_flexible(World& world, FlexibleBoundary& boundary, const RelaxCriterion& criterion,
                           const StepObserver& observer) {
  boundary.eps_rate = boundary.psi_rate = 0.0;
  RelaxResult result;
  while (result.steps < criterion.max_steps) {
    const std::uint64_t chunk = std::min(criterion.check_interval, criterion.max_steps - result.steps);
    advance_flexible(world, boundary, chunk);
    result.steps += chunk;
    result.measure = measure_equilibrium(world);
    if (observer && !observer(world)) {
      result.stopped = true;
      break;
    }
    if (result.steps >= criterion.min_steps && criterion.holds(result.measure)) {
      result.converged = true;
      break;
    }
  }
  return result;
}

PreparedState prepare_probe_state(World& world, double pressure, const ProbeParams& params, const RelaxCriterion& relax,
                                  const FlexibleObserver& observer) {
  PreparedState s;
  double periodic_ratio = 0.0;
  if (params.style == ProbeStyle::Continued) {
    evaluate_contacts(world);
    const Mat2 sigma = cell_stress(world);
    periodic_ratio = sigma(0, 0) / sigma(1, 1);
  }
  s.boundary = convert_to_flexible(world, pressure, &s.conversion);
  reset_energy_budget(world);  // the conversion changed the world by hand
  StepObserver step_observer;
  if (observer) step_observer = [&](const World& w) { return observer(w, s.boundary); };
  if (params.style == ProbeStyle::Relaxed) s.settle = relax_flexible(world, s.boundary, relax, step_observer);
  s.rve = define_rve(world, s.boundary);
  s.boundary.origin = s.rve.origin;
  if (params.style == ProbeStyle::Relaxed) return s;
  continue_cell_motion(world, s.boundary);
  s.boundary.damping_follows_flow = true;
  // Reloading: the compression goes on until the RVE's stress ratio has recovered.
  if (!(params.strain_rate > 0.0)) throw std::invalid_argument("continued probes: strain_rate must be > 0");
  Reload& r = s.reload;
  r.periodic_ratio = periodic_ratio;
  auto ratio_now = [&] {
    const Mat2 sigma = rve_stress(world, s.rve, RveBoundary::ThroughCenters).boundary_sum.sigma;
    return sigma(0, 0) / sigma(1, 1);
  };
  r.start_ratio = r.lowest_ratio = r.ratio = ratio_now();
  s.boundary.eps_rate = -params.strain_rate;
  s.boundary.psi_rate = 0.0;
  const double strain_per_step = params.strain_rate * world.dt;
  const auto min_steps = static_cast<std::uint64_t>(std::ceil(params.min_reload_strain / strain_per_step));
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(params.max_reload_strain / strain_per_step));
  const std::uint64_t every = std::max<std::uint64_t>(1, params.sample_interval);
  r.loading = s.boundary.cell_strain_rate.x() < 0.0;
  r.recovered = !r.loading;
  // The ratio's mean over the last strain_increment of the reloading: a fluctuation of the
  // RVE's stress must not end it.
  const auto window = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(params.strain_increment / (strain_per_step * static_cast<double>(every)))));
  std::vector<double> recent;
  double recent_sum = 0.0;
  while (r.loading) {
    r.recovered = r.steps >= min_steps && recent.size() == window &&
                  recent_sum / static_cast<double>(window) >= params.reload_ratio * r.start_ratio;
    if (r.recovered || r.steps >= max_steps) break;
    advance_flexible(world, s.boundary, every);
    r.steps += every;
    r.ratio = ratio_now();
    r.lowest_ratio = std::min(r.lowest_ratio, r.ratio);
    recent.push_back(r.ratio);
    recent_sum += r.ratio;
    if (recent.size() > window) {
      recent_sum -= recent.front();
      recent.erase(recent.begin());
    }
    if (step_observer && !step_observer(world)) break;
  }
  r.strain = static_cast<double>(r.steps) * strain_per_step;
  return s;
}

double rve_width(const World& world, const Rve& rve) {
  double lo = 1e300, hi = -1e300;
  for (std::uint32_t k : rve.peripheral) {
    lo = std::min(lo, world.particles.x[k]);
    hi = std::max(hi, world.particles.x[k]);
  }
  return hi - lo;
}

double rve_half_height(const World& world, const Rve& rve) {
  double lo = 1e300, hi = -1e300;
  for (std::uint32_t k : rve.peripheral) {
    lo = std::min(lo, world.particles.y[k] - rve.origin.y());
    hi = std::max(hi, world.particles.y[k] - rve.origin.y());
  }
  return 0.5 * (hi - lo);
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  LineFit f;
  if (n < 3) {
    f.slope = f.stderr_slope = std::numeric_limits<double>::quiet_NaN();
    return f;
  }
  double mx = 0.0, my = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  f.slope = sxy / sxx;  // ordinary least squares
  double ssr = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = y[k] - my - f.slope * (x[k] - mx);
    ssr += r * r;
  }
  f.stderr_slope = std::sqrt(ssr / static_cast<double>(n - 2) / sxx);
  return f;
}

namespace {

// The imposed increments of a probe for a given amount of strain s: |d eps_11| = s, or d psi
// such that the RVE's top and bottom edges strain by s.
void imposed_increments(ProbeKind kind, double s, double half_height, double& d_eps, double& d_psi) {
  d_eps = d_psi = 0.0;
  switch (kind) {
    case ProbeKind::Compression: d_eps = -s; break;
    case ProbeKind::Extension: d_eps = s; break;
    case ProbeKind::Bending: d_psi = s / half_height; break;
    case ProbeKind::Null: break;
  }
}

// Moduli from changes of the boundary-sum stresses over imposed and measured increments.
// For the null probe, the drift is expressed as the compression and bending moduli it would
// fake: changes over the increments `pseudo_eps` and `pseudo_psi` (the probe's own size).
void set_moduli(ProbeResult& r, const Rve& rve, double k, const std::array<MacroStress, 2>& d, double d_eps, double d_psi,
                const RveKinematics& m, std::array<ModulusPair, 2>& k_eps, std::array<ModulusPair, 2>& k_psi,
                std::array<ModulusPair, 2>& k_theta, std::array<ModulusPair, 2>* k_mu) {
  for (int v = 0; v < 2; ++v) {
    const double a_over_i = rve.area[v] / rve.i22[v];
    if (r.kind == ProbeKind::Compression || r.kind == ProbeKind::Extension || r.kind == ProbeKind::Null) {
      const double ds11 = d[v].sigma(0, 0);
      k_eps[v] = {ds11 / d_eps / k, ds11 / m.displacement_gradient(0, 0) / k};  // Eq. (9)
    }
    if (r.kind == ProbeKind::Bending || r.kind == ProbeKind::Null) {
      const double ds121 = d[v].sigma3[0][1][0];
      const double dT13 = d[v].torque[0];
      k_psi[v] = {2.0 / k * ds121 / d_psi * a_over_i, 2.0 / k * ds121 / m.psi_112 * a_over_i};  // Eq. (10)
      k_theta[v] = {dT13 / (-d_psi) * a_over_i / k, dT13 / m.theta_31 * a_over_i / k};          // Eq. (11), theta_3,1 = -psi
      if (k_mu) {
        const double dmu13 = d[v].couple[0];
        (*k_mu)[v] = {dmu13 / (-d_psi) * a_over_i / k, dmu13 / m.theta_31 * a_over_i / k};  // Eq. (12)
      }
    }
  }
}

MacroStress difference(const MacroStress& a, const MacroStress& b) {
  MacroStress d;
  d.sigma = b.sigma - a.sigma;
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 2; ++i) d.sigma3[j][k][i] = b.sigma3[j][k][i] - a.sigma3[j][k][i];
  d.couple = b.couple - a.couple;
  d.torque = b.torque - a.torque;
  d.volume = b.volume;
  return d;
}

// The probe's K_eps and K_psi again from the contact sums between r.before and r.after.
void set_contact_moduli(ProbeResult& r, const Rve& rve, double k, double d_eps, double d_psi) {
  std::array<MacroStress, 2> change;
  for (int v = 0; v < 2; ++v) change[v] = difference(r.before[v].contact_sum, r.after[v].contact_sum);
  std::array<ModulusPair, 2> unused;
  set_moduli(r, rve, k, change, d_eps, d_psi, r.kinematics, r.k_eps_contact, r.k_psi_contact, unused, nullptr);
}

void set_ratios(ProbeResult& r) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  switch (r.kind) {
    case ProbeKind::Compression:
    case ProbeKind::Extension: r.strain_ratio = r.kinematics.displacement_gradient(0, 0) / r.d_eps; break;
    case ProbeKind::Bending:
      r.strain_ratio = r.kinematics.psi_112 / r.d_psi;
      r.rotation_ratio = r.kinematics.theta_31 / -r.d_psi;
      break;
    case ProbeKind::Null: r.strain_ratio = r.rotation_ratio = nan; break;
  }
  if (r.kind != ProbeKind::Bending) r.rotation_ratio = nan;
}

// Of the RVE (equilibrium.hpp): the probe measures it, so it is what must be quasi-static.
std::vector<std::uint32_t> rve_members(const Rve& rve) {
  std::vector<std::uint32_t> m(rve.peripheral);
  m.insert(m.end(), rve.interior.begin(), rve.interior.end());
  m.insert(m.end(), rve.rattlers.begin(), rve.rattlers.end());
  return m;
}
double kinetic_ratio_now(const World& w, const Rve& rve) { return kinetic_ratio_of(w, rve_members(rve)); }

// What a probe of one increment records first: its kind and style, the imposed increments of
// Eqs. (1)-(2) for the RVE's half height, the RVE's stresses (both variants), the Voigt modulus.
ProbeResult start_probe(const World& world, const Rve& rve, ProbeKind kind, ProbeStyle style, double increment) {
  ProbeResult r;
  r.kind = kind;
  r.style = style;
  imposed_increments(kind, increment, rve_half_height(world, rve), r.d_eps, r.d_psi);
  for (int v = 0; v < 2; ++v) r.before[v] = rve_stress(world, rve, static_cast<RveBoundary>(v));
  r.voigt_modulus = voigt_modulus(world, rve, RveBoundary::ThroughCenters);
  return r;
}

ProbeResult run_relaxed(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                        const ProbeParams& params, const StepObserver& observer) {
  ProbeResult r = start_probe(world, rve, kind, ProbeStyle::Relaxed, params.strain_increment);
  const double k = world.params.law.kn;
  const double h = rve_half_height(world, rve);
  const Configuration reference = snapshot_configuration(world);
  r.reactions_before = side_reactions(world, boundary);
  const std::uint64_t step0 = world.step_count;
  // Ramp: constant rates of Eqs. (1)-(2).
  const double duration = static_cast<double>(params.ramp_steps) * world.dt;
  boundary.eps_rate = r.d_eps / duration;
  boundary.psi_rate = r.d_psi / duration;
  advance_flexible(world, boundary, params.ramp_steps);
  std::array<MacroStress, 2> ramp_change;
  for (int v = 0; v < 2; ++v)
    ramp_change[v] = difference(r.before[v].boundary_sum, rve_stress(world, rve, static_cast<RveBoundary>(v)).boundary_sum);
  const RveKinematics ramp_kin = rve_kinematics(reference, world, rve);
  r.relax = relax_flexible(world, boundary, params.relax, observer);
  r.steps = world.step_count - step0;
  for (int v = 0; v < 2; ++v) r.after[v] = rve_stress(world, rve, static_cast<RveBoundary>(v));
  r.reactions_after = side_reactions(world, boundary);
  r.kinematics = rve_kinematics(reference, world, rve);
  r.kinetic_ratio = kinetic_ratio_now(world, rve);
  // A null probe's drift is expressed over the increments a compression and a bending probe impose.
  double d_eps = r.d_eps, d_psi = r.d_psi;
  if (kind == ProbeKind::Null) {
    d_eps = -params.strain_increment;
    d_psi = params.strain_increment / h;
  }
  std::array<MacroStress, 2> change;
  for (int v = 0; v < 2; ++v) change[v] = difference(r.before[v].boundary_sum, r.after[v].boundary_sum);
  set_moduli(r, rve, k, change, d_eps, d_psi, r.kinematics, r.k_eps, r.k_psi, r.k_theta, &r.k_mu);
  set_contact_moduli(r, rve, k, d_eps, d_psi);
  set_moduli(r, rve, k, ramp_change, d_eps, d_psi, ramp_kin, r.k_eps_ramp, r.k_psi_ramp, r.k_theta_ramp, nullptr);
  set_ratios(r);
  return r;
}

ProbeResult run_continued(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                          const ProbeParams& params, const StepObserver& observer, bool keep_series) {
  if (!(params.strain_rate > 0.0)) throw std::invalid_argument("continued probe: strain_rate must be > 0");
  if (!(params.strain_increment > 0.0 && params.transient_transits >= 0.0))
    throw std::invalid_argument("continued probe: strain_increment must be > 0 and transient_transits >= 0");
  ProbeResult r;
  r.kind = kind;
  r.style = ProbeStyle::Continued;
  const double k = world.params.law.kn;
  const double h = rve_half_height(world, rve);
  // Rates: the loading's |d eps_11/dt|; bending moves the RVE's top and bottom edges as fast.
  double eps_rate = 0.0, psi_rate = 0.0;
  imposed_increments(kind, params.strain_rate, h, eps_rate, psi_rate);
  boundary.eps_rate = eps_rate;
  boundary.psi_rate = psi_rate;
  const double strain_per_step = params.strain_rate * world.dt;
  r.transient_strain = params.transient_transits * rve_width(world, rve) /
                       std::sqrt(world.params.law.kn / world.params.density) * params.strain_rate;
  const auto total =
      static_cast<std::uint64_t>(std::ceil((r.transient_strain + params.strain_increment) / strain_per_step));
  r.transient_steps = static_cast<std::uint64_t>(std::ceil(r.transient_strain / strain_per_step));
  const std::uint64_t every = std::max<std::uint64_t>(1, params.sample_interval);
  const Configuration reference = snapshot_configuration(world);
  r.voigt_modulus = voigt_modulus(world, rve, RveBoundary::ThroughCenters);
  const std::uint64_t step0 = world.step_count;
  const double t0 = world.time;
  // The null probe's drift is expressed against the strain a compression and a bending probe
  // would have imposed in the same time.
  double pseudo_eps_rate = eps_rate, pseudo_psi_rate = psi_rate;
  if (kind == ProbeKind::Null) {
    pseudo_eps_rate = -params.strain_rate;
    pseudo_psi_rate = params.strain_rate / h;
  }
  const std::vector<std::uint32_t> members = rve_members(rve);
  std::vector<double> x_eps, x_psi, m_eps, m_psi, m_theta;
  std::array<std::vector<double>, 2> s11, s121, t13, mu13, c11, c121;  // c: contact sums
  bool first_in_window = true;
  for (std::uint64_t s = 0;; ++s) {
    if (s % every == 0 || s == total) {
      const double t = world.time - t0;
      if (s >= r.transient_steps) {
        ProbeSample q;
        q.step = s;
        q.eps = pseudo_eps_rate * t;
        q.psi = pseudo_psi_rate * t;
        q.kinematics = rve_kinematics(reference, world, rve);
        const EquilibriumMeasure eq = measure_equilibrium(world);
        q.kinetic_ratio = kinetic_ratio_of(world, members);
        q.force_ratio = eq.force_ratio;
        std::array<RveStress, 2> full;
        for (int v = 0; v < 2; ++v) {
          full[v] = rve_stress(world, rve, static_cast<RveBoundary>(v));
          q.stress[v] = full[v].boundary_sum;
          q.contact_stress[v] = full[v].contact_sum;
          s11[v].push_back(q.stress[v].sigma(0, 0));
          s121[v].push_back(q.stress[v].sigma3[0][1][0]);
          c11[v].push_back(q.contact_stress[v].sigma(0, 0));
          c121[v].push_back(q.contact_stress[v].sigma3[0][1][0]);
          t13[v].push_back(q.stress[v].torque[0]);
          mu13[v].push_back(q.stress[v].couple[0]);
        }
        x_eps.push_back(q.eps);
        x_psi.push_back(q.psi);
        m_eps.push_back(q.kinematics.displacement_gradient(0, 0));
        m_psi.push_back(q.kinematics.psi_112);
        m_theta.push_back(q.kinematics.theta_31);
        if (first_in_window) {
          r.before = full;
          r.reactions_before = side_reactions(world, boundary);
          first_in_window = false;
        }
        r.after = full;
        r.kinetic_ratio = q.kinetic_ratio;
        if (keep_series) r.series.push_back(std::move(q));
      }
      if (observer && s > 0 && !observer(world)) {
        r.relax.stopped = true;
        break;
      }
    }
    if (s == total) break;
    // (records for the steps sampled above, and for an observer)
    const ContactsWantedScope restore(world);
    world.contacts_wanted = (s + 1) % every == 0 || s + 1 == total;
    step_flexible(world, boundary);
  }
  boundary.eps_rate = boundary.psi_rate = 0.0;
  r.steps = world.step_count - step0;
  r.samples = x_eps.size();
  r.reactions_after = side_reactions(world, boundary);
  if (r.samples < 3) throw std::invalid_argument("continued probe: fewer than 3 samples after the transient");
  // Over the fit window: imposed and measured increments between its ends.
  r.d_eps = x_eps.back() - x_eps.front();
  r.d_psi = x_psi.back() - x_psi.front();
  if (kind == ProbeKind::Null) r.d_eps = r.d_psi = 0.0;
  r.kinematics = RveKinematics{};
  r.kinematics.displacement_gradient(0, 0) = m_eps.back() - m_eps.front();
  r.kinematics.psi_112 = m_psi.back() - m_psi.front();
  r.kinematics.theta_31 = m_theta.back() - m_theta.front();
  r.kinematics.displacement_gradient(1, 1) =
      rve_kinematics(reference, world, rve).displacement_gradient(1, 1);  // whole probe (informative)
  // Slopes (least squares over the window) and secants (its ends).
  for (int v = 0; v < 2; ++v) {
    const double a_over_i = rve.area[v] / rve.i22[v];
    const bool axial = kind != ProbeKind::Bending;
    const bool bending = kind == ProbeKind::Bending || kind == ProbeKind::Null;
    if (axial) {
      const LineFit fi = fit_line(x_eps, s11[v]), fm = fit_line(m_eps, s11[v]);
      r.k_eps[v] = {fi.slope / k, fm.slope / k};  // Eq. (9)
      r.k_eps_contact[v] = {fit_line(x_eps, c11[v]).slope / k, fit_line(m_eps, c11[v]).slope / k};
      r.slope_stderr[v] = fi.stderr_slope / k;
      const double ds = s11[v].back() - s11[v].front();
      r.k_eps_ramp[v] = {ds / (x_eps.back() - x_eps.front()) / k, ds / (m_eps.back() - m_eps.front()) / k};
    }
    if (bending) {
      const LineFit fi = fit_line(x_psi, s121[v]), fm = fit_line(m_psi, s121[v]);
      r.k_psi[v] = {2.0 / k * fi.slope * a_over_i, 2.0 / k * fm.slope * a_over_i};  // Eq. (10)
      r.k_psi_contact[v] = {2.0 / k * fit_line(x_psi, c121[v]).slope * a_over_i,
                            2.0 / k * fit_line(m_psi, c121[v]).slope * a_over_i};
      if (!axial) r.slope_stderr[v] = 2.0 / k * fi.stderr_slope * a_over_i;
      std::vector<double> minus_psi(x_psi.size());
      for (std::size_t q = 0; q < x_psi.size(); ++q) minus_psi[q] = -x_psi[q];  // theta_3,1 = -psi (Eq. 2)
      r.k_theta[v] = {fit_line(minus_psi, t13[v]).slope * a_over_i / k, fit_line(m_theta, t13[v]).slope * a_over_i / k};  // Eq. (11)
      r.k_mu[v] = {fit_line(minus_psi, mu13[v]).slope * a_over_i / k, fit_line(m_theta, mu13[v]).slope * a_over_i / k};  // Eq. (12)
      const double ds = s121[v].back() - s121[v].front(), dt = t13[v].back() - t13[v].front();
      const double dpsi = x_psi.back() - x_psi.front();
      r.k_psi_ramp[v] = {2.0 / k * ds / dpsi * a_over_i, 2.0 / k * ds / (m_psi.back() - m_psi.front()) * a_over_i};
      r.k_theta_ramp[v] = {dt / -dpsi * a_over_i / k, dt / (m_theta.back() - m_theta.front()) * a_over_i / k};
    }
  }
  set_ratios(r);
  if (kind != ProbeKind::Null) {
    // Over the window, as fitted: slope of the measured against the imposed measure.
    if (kind == ProbeKind::Bending) {
      r.strain_ratio = fit_line(x_psi, m_psi).slope;
      std::vector<double> minus_psi(x_psi.size());
      for (std::size_t q = 0; q < x_psi.size(); ++q) minus_psi[q] = -x_psi[q];
      r.rotation_ratio = fit_line(minus_psi, m_theta).slope;
    } else {
      r.strain_ratio = fit_line(x_eps, m_eps).slope;
    }
  }
  return r;
}

}  // namespace

// The stiffness probe's increment, as a fraction of the nominal one (run_stiffness_probe).
constexpr double kLinear = 1e-4;

ProbeResult run_stiffness_probe(const World& world, const FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                                const ProbeParams& params, StiffnessSolution* solution) {
  StiffnessSystem system(world, boundary);
  return run_stiffness_probe(system, world, rve, kind, params, solution);
}

ProbeResult run_stiffness_probe(StiffnessSystem& system, const World& world, const Rve& rve, ProbeKind kind,
                                const ProbeParams& params, StiffnessSolution* solution) {
  ProbeResult r = start_probe(world, rve, kind, ProbeStyle::Stiffness, params.strain_increment);
  const double k = world.params.law.kn;
  const double h = rve_half_height(world, rve);
  const Configuration reference = snapshot_configuration(world);
  // The response is linear in the increment: it is applied scaled by kLinear, so that the
  // positions' own change (second order, a relative 2e-4 between compression and extension at
  // the nominal 1e-4) stays out of the sums, and the measures are scaled back.
  StiffnessSolution s = system.solve(kLinear * r.d_eps, kLinear * r.d_psi);

  const World after = apply_increment(world, s);
  auto extrapolate = [](const MacroStress& before, MacroStress& a) {
    const MacroStress d = difference(before, a);
    a.sigma = before.sigma + d.sigma / kLinear;
    for (int j = 0; j < 2; ++j)
      for (int l = 0; l < 2; ++l)
        for (int i = 0; i < 2; ++i) a.sigma3[j][l][i] = before.sigma3[j][l][i] + d.sigma3[j][l][i] / kLinear;
    a.couple = before.couple + d.couple / kLinear;
    a.torque = before.torque + d.torque / kLinear;
  };
  for (int v = 0; v < 2; ++v) {
    r.after[v] = rve_stress(after, rve, static_cast<RveBoundary>(v));  // mismatches: of the state after kLinear
    extrapolate(r.before[v].boundary_sum, r.after[v].boundary_sum);
    extrapolate(r.before[v].contact_sum, r.after[v].contact_sum);
  }
  r.kinematics = rve_kinematics(reference, after, rve);
  r.kinematics.displacement_gradient /= kLinear;
  r.kinematics.psi_112 /= kLinear;
  r.kinematics.rotation /= kLinear;
  r.kinematics.theta_31 /= kLinear;
  r.kinematics.theta_32 /= kLinear;
  r.steps = static_cast<std::uint64_t>(s.iterations);  // active sets tried
  r.active_set_converged = s.converged;
  // A null probe imposes nothing: its change is zero by construction (no drift without dynamics).
  double d_eps = r.d_eps, d_psi = r.d_psi;
  if (kind == ProbeKind::Null) {
    d_eps = -params.strain_increment;
    d_psi = params.strain_increment / h;
  }
  std::array<MacroStress, 2> change;
  for (int v = 0; v < 2; ++v) change[v] = difference(r.before[v].boundary_sum, r.after[v].boundary_sum);
  set_moduli(r, rve, k, change, d_eps, d_psi, r.kinematics, r.k_eps, r.k_psi, r.k_theta, &r.k_mu);
  set_contact_moduli(r, rve, k, d_eps, d_psi);
  set_ratios(r);
  if (solution) *solution = std::move(s);
  return r;
}

ProbeResult run_probe(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                      const ProbeParams& params, const StepObserver& observer, bool keep_series) {
  switch (params.style) {
    case ProbeStyle::Continued: return run_continued(world, boundary, rve, kind, params, observer, keep_series);
    case ProbeStyle::Stiffness: return run_stiffness_probe(world, boundary, rve, kind, params);
    case ProbeStyle::Relaxed: break;
  }
  return run_relaxed(world, boundary, rve, kind, params, observer);
}

}  // namespace granbend
