#pragma once
// Live plots (Qt Charts): the initial loading (stress ratio and volumetric strain against
// strain, one curve per member), the moduli against the saved state's strain as probes finish
// (every member's value as a dot, the ensemble mean with +- one standard error bars once
// members finish, the paper's values as reference markers), and the equilibrium residual (log
// axis) against the member's steps. The panel only displays numbers computed elsewhere
// (run_member, aggregate_members); it computes no physics.
#include <QStringList>
#include <QWidget>
#include <map>
#include <vector>
#include <nlohmann/json.hpp>
#include <string>

#include "app/experiment.hpp"

class QChart;
class QChartView;
class QTimer;
class QLineSeries;
class QScatterSeries;
class QValueAxis;
class QLogValueAxis;
class QAbstractSeries;

namespace granbend::gui {

class PlotsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit PlotsPanel(QWidget* parent = nullptr);

  /// Clears everything; `shape` and `particles` pick the paper's reference rows, and the
  /// moduli plots' strain axes span the saved states' strains (`state_strains`, fractions).
  void reset(const std::string& shape, std::size_t particles, const std::vector<double>& state_strains = {});
  void add_curve_point(const LiveCurvePoint& p);
  void add_residual(const LiveResidual& r);
  void member_begins(std::uint64_t seed);
  void add_probe(const LiveProbe& p);
  /// The ensemble so far (results.json layout): mean +- stderr per strain state.
  void set_results(const nlohmann::json& results);

  /// Points received by each plot ("loading", "K_eps", "K_psi", "residual"), for tests.
  std::map<std::string, int> point_counts() const;
  /// Draws the residual points that wait (they arrive at every check of a relaxation, tens a
  /// second, and Qt Charts recomputes a whole series on each append; so they are added in
  /// batches, at most kResidualBatchMs apart).
  void flush_residuals();
  static constexpr int kResidualBatchMs = 250;
  QChartView* chart_view(const std::string& name) const;
  /// The tick labels of a chart's axis as Qt draws them (tests: distinct, in order).
  static QStringList tick_labels(const QValueAxis* axis);

 private:
  struct Axes {
    QValueAxis* x = nullptr;
    QValueAxis* y = nullptr;
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    bool empty = true;
    // The narrowest x span shown (data units), and whether x = 0 is always in view (the
    // moduli's state strains: one saved state alone spanned 2e-4 % and read "1 1 1 1 1").
    double min_dx = 1e-3;
    bool x_from_zero = false;
    std::vector<double> fixed_x;  // x values always in view (the preset's state strains)
    void grow(double x, double y);
    void apply(double pad_fraction = 0.05);
  };
  QLineSeries* member_series(std::map<std::uint64_t, QLineSeries*>& map, std::uint64_t seed, QChart* chart,
                             QValueAxis* x, QAbstractSeries* axis_owner, const QString& prefix, bool volumetric);
  void add_modulus_dot(const std::string& which, double strain_percent, double value, bool flagged);
  void rebuild_means();

  QChartView* loading_view_ = nullptr;
  QChartView* keps_view_ = nullptr;
  QChartView* kpsi_view_ = nullptr;
  QChartView* residual_view_ = nullptr;
  Axes loading_axes_, keps_axes_, kpsi_axes_;
  QValueAxis* volumetric_axis_ = nullptr;
  double vol0_ = 0, vol1_ = 0;
  std::map<std::uint64_t, QLineSeries*> ratio_series_, volumetric_series_;
  std::map<std::string, QScatterSeries*> dots_;       // "K_eps_load", "K_eps_unload", "K_psi", "K_theta"
  std::map<std::string, QScatterSeries*> means_;      // the same keys
  std::map<std::string, QScatterSeries*> reference_;  // the paper's
  std::vector<QLineSeries*> error_bars_;
  QLineSeries* force_residual_ = nullptr;
  QLineSeries* moment_residual_ = nullptr;
  QValueAxis* residual_x_ = nullptr;
  QLogValueAxis* residual_y_ = nullptr;
  double residual_min_ = 1e300, residual_max_ = 0, residual_steps_ = 0;
  std::uint64_t residual_seed_ = ~0ull;
  std::vector<LiveResidual> pending_residuals_;
  QTimer* residual_timer_ = nullptr;
  std::map<std::string, int> counts_;
};

}  // namespace granbend::gui
