#include "plots_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QGridLayout>
#include <QLegendMarker>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QScatterSeries>
#include <QTimer>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "paper_values.hpp"

namespace granbend::gui {

namespace {

const QColor kLoad(31, 119, 180), kUnload(255, 127, 14), kPsi(44, 160, 44), kTheta(148, 103, 189);
const QColor kRatio(31, 119, 180), kVolumetric(214, 39, 40);

QChartView* make_view(QChart* chart, QWidget* parent) {
  chart->setMargins(QMargins(4, 4, 4, 4));
  chart->legend()->setAlignment(Qt::AlignBottom);
  QFont f = chart->legend()->font();
  f.setPointSizeF(f.pointSizeF() * 0.85);
  chart->legend()->setFont(f);
  auto* view = new QChartView(chart, parent);
  view->setRenderHint(QPainter::Antialiasing);
  view->setMinimumSize(260, 200);
  return view;
}

QValueAxis* value_axis(const QString& title) {
  auto* a = new QValueAxis;
  a->setTitleText(title);
  a->setLabelFormat("%.2g");
  a->setTickCount(5);
  QFont f = a->titleFont();
  f.setPointSizeF(f.pointSizeF() * 0.85);
  a->setTitleFont(f);
  return a;
}

QScatterSeries* scatter(QChart* chart, QValueAxis* x, QValueAxis* y, const QString& name, QColor colour, double size,
                        QScatterSeries::MarkerShape shape, bool hollow) {
  auto* s = new QScatterSeries;
  s->setName(name);
  s->setMarkerShape(shape);
  s->setMarkerSize(size);
  if (hollow) {
    s->setColor(Qt::transparent);
    s->setBorderColor(colour);
    QPen pen(colour);
    pen.setWidthF(2.0);
    s->setPen(pen);
  } else {
    s->setColor(colour);
    s->setBorderColor(colour.darker(130));
  }
  chart->addSeries(s);
  s->attachAxis(x);
  s->attachAxis(y);
  return s;
}

// Compact legends: the means carry the names; the members' dots and the second reference do not.
void hide_legend(QChart* chart, std::initializer_list<QAbstractSeries*> series) {
  for (QAbstractSeries* s : series)
    for (QLegendMarker* m : chart->legend()->markers(s)) m->setVisible(false);
}

}  // namespace

void PlotsPanel::Axes::grow(double px, double py) {
  if (!std::isfinite(px) || !std::isfinite(py)) return;
  if (empty) {
    x0 = x1 = px;
    y0 = y1 = py;
    empty = false;
  }
  x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
}

namespace {

// The shortest label format that gives every tick a label of its own, within a hundredth of the
// tick spacing of the tick's value, and without an exponent ("%.2g" printed 0.9999..1.0001 as "1"
// five times, and a tick at min + k * interval = -2.8e-17 as that): "%.<p>g" first (0.5, not
// 0.50: narrow axes elide long labels), else "%.<d>f".
// The values at which Qt draws the axis' ticks (fixed: min + k (max - min) / (count - 1);
// dynamic: anchor + k interval within the range).
std::vector<double> tick_values(const QValueAxis* axis) {
  std::vector<double> out;
  if (axis->tickType() == QValueAxis::TicksDynamic && axis->tickInterval() > 0.0) {
    const double step = axis->tickInterval(), anchor = axis->tickAnchor();
    for (double k = std::ceil((axis->min() - anchor) / step - 1e-9); anchor + k * step <= axis->max() + 1e-9 * step; ++k)
      out.push_back(anchor + k * step);
    return out;
  }
  const int ticks = std::max(2, axis->tickCount());
  for (int k = 0; k < ticks; ++k) out.push_back(axis->min() + k * (axis->max() - axis->min()) / (ticks - 1));
  return out;
}

void set_label_decimals(QValueAxis* axis) {
  const std::vector<double> values = tick_values(axis);
  const double step = values.size() > 1 ? values[1] - values[0] : 1.0;
  auto fits = [&](const QString& format) {
    QStringList labels;
    for (double v : values) {
      const QString label = QString::asprintf(format.toLatin1().constData(), v);
      if (labels.contains(label) || label.contains('e') || std::abs(label.toDouble() - v) > 0.01 * step) return false;
      labels << label;
    }
    return true;
  };
  for (int p = 1; p <= 6; ++p)
    if (fits(QString("%.%1g").arg(p))) return axis->setLabelFormat(QString("%.%1g").arg(p));
  for (int d = 0; d <= 8; ++d)
    if (fits(QString("%.%1f").arg(d)) || d == 8) return axis->setLabelFormat(QString("%.%1f").arg(d));
}

// [lo, hi] padded, at least `span` wide (centred on the data), then rounded to nice numbers.
void set_nice_range(QValueAxis* axis, double lo, double hi, double span, double pad) {
  if (hi - lo < span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * span;
    hi = mid + 0.5 * span;
  }
  const double d = hi - lo;
  axis->setRange(lo - pad * d, hi + pad * d);
  axis->applyNiceNumbers();
  // Ticks counted from 0 rather than from min: min + k * interval put the tick at 0 at -2.8e-17,
  // which printed as "-0.0".
  axis->setTickInterval((axis->max() - axis->min()) / std::max(1, axis->tickCount() - 1));
  axis->setTickAnchor(0.0);
  axis->setTickType(QValueAxis::TicksDynamic);
  set_label_decimals(axis);
}

}  // namespace

void PlotsPanel::Axes::apply(double pad) {
  if (empty && fixed_x.empty()) return;
  double xa = empty ? fixed_x.front() : x0, xb = empty ? fixed_x.front() : x1;
  for (double v : fixed_x) xa = std::min(xa, v), xb = std::max(xb, v);
  if (x_from_zero) xa = std::min(xa, 0.0), xb = std::max(xb, 0.0);
  double xspan = min_dx;
  // From zero: the span grows upward, so 0 stays the left end rather than the centre.
  if (x_from_zero && xb - xa < min_dx && xa >= 0.0) xb = xa + min_dx, xspan = 0.0;
  set_nice_range(x, xa, xb, xspan, pad);
  if (empty) return;
  set_nice_range(y, y0, y1, std::max(1e-3, 0.05 * std::max(std::abs(y0), std::abs(y1))), pad);
}

QStringList PlotsPanel::tick_labels(const QValueAxis* axis) {
  QStringList out;
  const QByteArray format = axis->labelFormat().toLatin1();
  for (double v : tick_values(axis)) out << QString::asprintf(format.constData(), v);
  return out;
}

PlotsPanel::PlotsPanel(QWidget* parent) : QWidget(parent) {
  residual_timer_ = new QTimer(this);
  residual_timer_->setSingleShot(true);
  connect(residual_timer_, &QTimer::timeout, this, &PlotsPanel::flush_residuals);
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(2);

  // Initial loading.
  auto* loading = new QChart;
  loading->setTitle("Initial loading");
  loading_axes_.x = value_axis("strain eps_11 [%]");
  loading_axes_.y = value_axis("sigma_11 / sigma_22");
  volumetric_axis_ = value_axis("vol. strain [%]");
  volumetric_axis_->setLinePenColor(kVolumetric);
  volumetric_axis_->setLabelsColor(kVolumetric);
  volumetric_axis_->setTickCount(3);  // the right axis is narrow: five ticks elided "-0.25" to "-0...."
  loading->addAxis(loading_axes_.x, Qt::AlignBottom);
  loading->addAxis(loading_axes_.y, Qt::AlignLeft);
  loading->addAxis(volumetric_axis_, Qt::AlignRight);
  loading_view_ = make_view(loading, this);

  // K_eps.
  auto* keps = new QChart;
  keps->setTitle("K_eps (Eq. 9)");
  keps_axes_.x = value_axis("state strain [%]");
  keps_axes_.y = value_axis("K_eps / k");
  keps_axes_.y->setLabelFormat("%.2f");  // "%.2g" printed the tick at min + k * interval = -2.8e-17
  keps_axes_.x_from_zero = true;
  keps_axes_.min_dx = 1.0;  // % strain
  keps->addAxis(keps_axes_.x, Qt::AlignBottom);
  keps->addAxis(keps_axes_.y, Qt::AlignLeft);
  dots_["K_eps_load"] = scatter(keps, keps_axes_.x, keps_axes_.y, "load (members)", kLoad.lighter(140), 6,
                                QScatterSeries::MarkerShapeCircle, false);
  dots_["K_eps_unload"] = scatter(keps, keps_axes_.x, keps_axes_.y, "unload (members)", kUnload.lighter(140), 6,
                                  QScatterSeries::MarkerShapeCircle, false);
  means_["K_eps_load"] = scatter(keps, keps_axes_.x, keps_axes_.y, "load", kLoad, 11,
                                 QScatterSeries::MarkerShapeRectangle, false);
  means_["K_eps_unload"] = scatter(keps, keps_axes_.x, keps_axes_.y, "unload", kUnload, 11,
                                   QScatterSeries::MarkerShapeRectangle, false);
  reference_["K_eps_load"] = scatter(keps, keps_axes_.x, keps_axes_.y, "paper", kLoad, 14,
                                     QScatterSeries::MarkerShapeTriangle, true);
  reference_["K_eps_unload"] = scatter(keps, keps_axes_.x, keps_axes_.y, "paper unload", kUnload, 14,
                                       QScatterSeries::MarkerShapeTriangle, true);
  // Probes that a check flagged (engine/probe_checks.hpp): drawn, but not in the means.
  dots_["flagged_K_eps"] = scatter(keps, keps_axes_.x, keps_axes_.y, "flagged (not in the mean)", QColor(150, 150, 150), 8,
                                   QScatterSeries::MarkerShapeStar, false);
  keps_view_ = make_view(keps, this);
  hide_legend(keps, {dots_["K_eps_load"], dots_["K_eps_unload"], reference_["K_eps_unload"]});

  // K_psi and K_theta.
  auto* kpsi = new QChart;
  kpsi->setTitle("K_psi, K_theta (Eqs. 10-11)");
  kpsi_axes_.x = value_axis("state strain [%]");
  kpsi_axes_.y = value_axis("modulus / k");
  kpsi_axes_.y->setLabelFormat("%.2f");
  kpsi_axes_.x_from_zero = true;
  kpsi_axes_.min_dx = 1.0;
  kpsi->addAxis(kpsi_axes_.x, Qt::AlignBottom);
  kpsi->addAxis(kpsi_axes_.y, Qt::AlignLeft);
  dots_["K_psi"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "K_psi (members)", kPsi.lighter(140), 6,
                           QScatterSeries::MarkerShapeCircle, false);
  dots_["K_theta"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "K_theta (members)", kTheta.lighter(140), 6,
                             QScatterSeries::MarkerShapeCircle, false);
  means_["K_psi"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "K_psi", kPsi, 11,
                            QScatterSeries::MarkerShapeRectangle, false);
  means_["K_theta"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "K_theta", kTheta, 11,
                              QScatterSeries::MarkerShapeRectangle, false);
  reference_["K_psi"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "paper", kPsi, 14,
                                QScatterSeries::MarkerShapeTriangle, true);
  reference_["K_theta"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "paper K_theta (< 0.001)", kTheta, 14,
                                  QScatterSeries::MarkerShapeTriangle, true);
  dots_["flagged_K_psi"] = scatter(kpsi, kpsi_axes_.x, kpsi_axes_.y, "flagged (not in the mean)", QColor(150, 150, 150), 8,
                                   QScatterSeries::MarkerShapeStar, false);
  kpsi_view_ = make_view(kpsi, this);
  hide_legend(kpsi, {dots_["K_psi"], dots_["K_theta"], reference_["K_theta"]});

  // Residual.
  auto* residual = new QChart;
  residual->setTitle("Equilibrium residual");
  residual_x_ = value_axis("steps (current member)");
  residual_x_->setLabelFormat("%.0f");
  residual_x_->setTickCount(3);
  residual_y_ = new QLogValueAxis;
  residual_y_->setTitleText("force / moment ratio");
  // Short labels ("1e-04"): with "%g" and the title at full size the labels were elided ("...").
  residual_y_->setLabelFormat("%.0e");
  {
    QFont f = residual_y_->titleFont();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    f.setBold(false);
    residual_y_->setTitleFont(f);
  }
  residual_y_->setMinorTickCount(0);
  residual_y_->setBase(10.0);
  residual->addAxis(residual_x_, Qt::AlignBottom);
  residual->addAxis(residual_y_, Qt::AlignLeft);
  force_residual_ = new QLineSeries;
  force_residual_->setName("force ratio");
  moment_residual_ = new QLineSeries;
  moment_residual_->setName("moment ratio");
  for (QLineSeries* s : {force_residual_, moment_residual_}) {
    residual->addSeries(s);
    s->attachAxis(residual_x_);
    s->attachAxis(residual_y_);
  }
  residual_view_ = make_view(residual, this);

  grid->addWidget(loading_view_, 0, 0);
  grid->addWidget(residual_view_, 0, 1);
  grid->addWidget(keps_view_, 1, 0);
  grid->addWidget(kpsi_view_, 1, 1);
  reset("circle", 256);
}

void PlotsPanel::reset(const std::string& shape, std::size_t particles, const std::vector<double>& state_strains) {
  pending_residuals_.clear();
  residual_timer_->stop();
  QChart* loading = loading_view_->chart();
  for (auto* map : {&ratio_series_, &volumetric_series_})
    for (auto& [seed, s] : *map) {
      loading->removeSeries(s);
      delete s;
    }
  ratio_series_.clear();
  volumetric_series_.clear();
  // Back to fixed ticks (set_nice_range made them dynamic, with the last run's interval).
  for (QValueAxis* a : {loading_axes_.x, loading_axes_.y, keps_axes_.x, keps_axes_.y, kpsi_axes_.x, kpsi_axes_.y})
    a->setTickType(QValueAxis::TicksFixed);
  loading_axes_.empty = true;
  loading_axes_.x->setRange(0, 1);
  loading_axes_.y->setRange(0, 2);
  vol0_ = vol1_ = 0;
  volumetric_axis_->setRange(-0.5, 0.5);
  for (auto* map : {&dots_, &means_, &reference_})
    for (auto& [k, s] : *map) s->clear();
  for (QLineSeries* bar : error_bars_) {
    bar->chart()->removeSeries(bar);
    delete bar;
  }
  error_bars_.clear();
  keps_axes_.empty = kpsi_axes_.empty = true;
  keps_axes_.fixed_x.clear();
  for (double e : state_strains) keps_axes_.fixed_x.push_back(100.0 * e);
  kpsi_axes_.fixed_x = keps_axes_.fixed_x;
  force_residual_->clear();
  moment_residual_->clear();
  residual_min_ = 1e300, residual_max_ = 0, residual_steps_ = 0;
  residual_seed_ = ~0ull;
  residual_x_->setRange(0, 1000);
  residual_y_->setBase(100.0);  // until the first points: 1e-06 ... 1e+00, the range of a relaxation
  residual_y_->setRange(1e-6, 1.0);
  counts_ = {{"loading", 0}, {"K_eps", 0}, {"K_psi", 0}, {"residual", 0}};
  // The paper's values for this shape and (nearest) size.
  for (const PaperModuli& m : paper_moduli_for(shape, particles)) {
    const double x = 100.0 * m.strain;
    reference_["K_eps_load"]->append(x, m.k_load);
    reference_["K_eps_unload"]->append(x, m.k_unload);
    reference_["K_psi"]->append(x, m.k_psi);
    reference_["K_theta"]->append(x, 0.0);
    keps_axes_.grow(x, m.k_load);
    keps_axes_.grow(x, m.k_unload);
    kpsi_axes_.grow(x, m.k_psi);
    kpsi_axes_.grow(x, 0.0);
  }
  keps_axes_.apply(0.1);
  kpsi_axes_.apply(0.1);
  for (QValueAxis* a : {loading_axes_.x, loading_axes_.y, volumetric_axis_}) set_label_decimals(a);
}

QLineSeries* PlotsPanel::member_series(std::map<std::uint64_t, QLineSeries*>& map, std::uint64_t seed, QChart* chart,
                                       QValueAxis* x, QAbstractSeries*, const QString& prefix, bool volumetric) {
  auto it = map.find(seed);
  if (it != map.end()) return it->second;
  auto* s = new QLineSeries;
  s->setName(prefix);
  QPen pen(volumetric ? kVolumetric : kRatio);
  pen.setWidthF(1.5);
  if (volumetric) pen.setStyle(Qt::DashLine);
  s->setPen(pen);
  chart->addSeries(s);
  s->attachAxis(x);
  s->attachAxis(volumetric ? volumetric_axis_ : loading_axes_.y);
  // One legend entry per quantity, not per member.
  if (!map.empty())
    for (QLegendMarker* m : chart->legend()->markers(s)) m->setVisible(false);
  map[seed] = s;
  return s;
}

void PlotsPanel::member_begins(std::uint64_t seed) {
  pending_residuals_.clear();  // the last member's, about to be cleared anyway
  residual_timer_->stop();
  residual_seed_ = seed;
  force_residual_->clear();
  moment_residual_->clear();
  residual_min_ = 1e300, residual_max_ = 0, residual_steps_ = 0;
}

void PlotsPanel::add_curve_point(const LiveCurvePoint& p) {
  QChart* chart = loading_view_->chart();
  QLineSeries* ratio = member_series(ratio_series_, p.seed, chart, loading_axes_.x, nullptr, "stress ratio", false);
  QLineSeries* vol =
      member_series(volumetric_series_, p.seed, chart, loading_axes_.x, nullptr, "volumetric strain", true);
  if (p.final_curve && !ratio->property("final").toBool()) {
    // The stage's own record replaces the live points (same quantities, every record).
    ratio->clear();
    vol->clear();
    ratio->setProperty("final", true);
  }
  const double x = 100.0 * p.strain_11, v = 100.0 * p.volumetric_strain;
  ratio->append(x, p.stress_ratio);
  vol->append(x, v);
  loading_axes_.grow(x, p.stress_ratio);
  loading_axes_.grow(x, 0.0);
  vol0_ = std::min(vol0_, v), vol1_ = std::max(vol1_, v);
  loading_axes_.apply();
  const double dv = std::max(vol1_ - vol0_, 0.05);
  volumetric_axis_->setRange(vol0_ - 0.05 * dv, vol1_ + 0.05 * dv);
  volumetric_axis_->applyNiceNumbers();
  set_label_decimals(volumetric_axis_);
  ++counts_["loading"];
}

namespace {
bool plottable_on_log_axis(double v) { return v > 0.0 && std::isfinite(v); }
}  // namespace

void PlotsPanel::add_residual(const LiveResidual& r) {
  if (r.seed != residual_seed_) member_begins(r.seed);  // so a batch holds one member's points
  if (!plottable_on_log_axis(r.force_ratio) && !plottable_on_log_axis(r.moment_ratio)) return;
  ++counts_["residual"];
  pending_residuals_.push_back(r);
  if (!residual_timer_->isActive()) residual_timer_->start(kResidualBatchMs);
}

void PlotsPanel::flush_residuals() {
  residual_timer_->stop();
  if (pending_residuals_.empty()) return;
  QList<QPointF> force, moment;
  for (const LiveResidual& r : pending_residuals_) {
    const double x = static_cast<double>(r.member_steps);
    for (auto [list, value] : {std::pair{&force, r.force_ratio}, std::pair{&moment, r.moment_ratio}}) {
      if (!plottable_on_log_axis(value)) continue;
      list->push_back(QPointF(x, value));
      residual_min_ = std::min(residual_min_, value);
      residual_max_ = std::max(residual_max_, value);
    }
    residual_steps_ = std::max(residual_steps_, x);
  }
  pending_residuals_.clear();
  // One append per series (Qt Charts recomputes the series on each change).
  for (auto [series, list] : {std::pair{force_residual_, &force}, std::pair{moment_residual_, &moment}}) {
    if (list->isEmpty()) continue;
    // Bounded memory and drawing time over long relaxations: keep every other point.
    if (series->count() + list->size() > 3000) {
      const QList<QPointF> pts = series->points() + *list;
      QList<QPointF> kept;
      for (qsizetype i = 0; i < pts.size(); i += 2) kept.push_back(pts[i]);
      series->replace(kept);
    } else {
      series->append(*list);
    }
  }
  if (!(residual_max_ > 0.0)) return;
  residual_x_->setRange(0, std::max(100.0, residual_steps_));  // "%.0f" of 0, 0.5, 1 read "0 0 1"
  // At most ~4 labelled ticks: Qt Charts elides a log axis' labels to "..." when the ticks are
  // closer than a label's height, so a wide range gets a tick every 2, 3, ... decades.
  const double lo = std::floor(std::log10(residual_min_)), hi = std::ceil(std::log10(residual_max_ * 1.0001));
  const double decades_per_tick = std::max(1.0, std::ceil((hi - lo) / 4.0));
  residual_y_->setBase(std::pow(10.0, decades_per_tick));
  residual_y_->setRange(std::pow(10.0, decades_per_tick * std::floor(lo / decades_per_tick)),
                        std::pow(10.0, decades_per_tick * std::ceil(hi / decades_per_tick)));
}

void PlotsPanel::add_modulus_dot(const std::string& which, double x, double value, bool flagged) {
  if (!std::isfinite(value)) return;
  dots_[flagged ? (which.rfind("K_eps", 0) == 0 ? "flagged_K_eps" : "flagged_K_psi") : which]->append(x, value);
  Axes& axes = which.rfind("K_eps", 0) == 0 ? keps_axes_ : kpsi_axes_;
  axes.grow(x, value);
  axes.apply(0.1);
  ++counts_[which.rfind("K_eps", 0) == 0 ? "K_eps" : "K_psi"];
}

void PlotsPanel::add_probe(const LiveProbe& p) {
  if (!p.primary) return;  // a comparison style's probe: its means are in the results, not plotted
  const double x = 100.0 * p.strain;
  const nlohmann::json& v = p.record["variants"]["through_centers"];
  auto value = [](const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); };
  const bool flagged = p.record.contains("flags") && !p.record["flags"].empty();
  if (p.kind == "compression") add_modulus_dot("K_eps_load", x, value(v["K_eps"]["imposed"]), flagged);
  if (p.kind == "extension") add_modulus_dot("K_eps_unload", x, value(v["K_eps"]["imposed"]), flagged);
  if (p.kind == "bending") {
    add_modulus_dot("K_psi", x, value(v["K_psi"]["imposed"]), flagged);
    add_modulus_dot("K_theta", x, value(v["K_theta"]["imposed"]), flagged);
  }
}

void PlotsPanel::set_results(const nlohmann::json& results) {
  for (auto& [k, s] : means_) s->clear();
  for (QLineSeries* bar : error_bars_) {
    bar->chart()->removeSeries(bar);
    delete bar;
  }
  error_bars_.clear();
  if (!results.contains("by_state")) return;
  for (const nlohmann::json& state : results["by_state"]) {
    const double x = 100.0 * state["strain"].get<double>();
    for (auto& [key, series] : means_) {
      const nlohmann::json& m = state["moduli"].value(key, nlohmann::json::object());
      if (!m.contains("mean") || !m["mean"].is_number()) continue;
      const double mean = m["mean"].get<double>(), se = m["stderr"].is_number() ? m["stderr"].get<double>() : 0.0;
      series->append(x, mean);
      // The error bar: a vertical segment mean +- stderr with short caps.
      QChart* chart = series->chart();
      auto* bar = new QLineSeries;
      const double cap = 0.03 * std::max(0.5, (key.rfind("K_eps", 0) == 0 ? keps_axes_ : kpsi_axes_).x1);
      bar->append(x - cap, mean - se);
      bar->append(x + cap, mean - se);
      bar->append(x, mean - se);
      bar->append(x, mean + se);
      bar->append(x - cap, mean + se);
      bar->append(x + cap, mean + se);
      QPen pen(series->color().darker(110));
      pen.setWidthF(1.5);
      bar->setPen(pen);
      chart->addSeries(bar);
      for (QAbstractAxis* a : series->attachedAxes()) bar->attachAxis(a);
      for (QLegendMarker* marker : chart->legend()->markers(bar)) marker->setVisible(false);
      error_bars_.push_back(bar);
      Axes& axes = key.rfind("K_eps", 0) == 0 ? keps_axes_ : kpsi_axes_;
      axes.grow(x, mean - se);
      axes.grow(x, mean + se);
      axes.apply(0.1);
    }
  }
}

std::map<std::string, int> PlotsPanel::point_counts() const { return counts_; }

QChartView* PlotsPanel::chart_view(const std::string& name) const {
  if (name == "loading") return loading_view_;
  if (name == "K_eps") return keps_view_;
  if (name == "K_psi") return kpsi_view_;
  if (name == "residual") return residual_view_;
  return nullptr;
}

}  // namespace granbend::gui
