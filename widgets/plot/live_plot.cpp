#include "plot/live_plot.hpp"

#include <QApplication>
#include <QBrush>
#include <QEvent>
#include <QKeyEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPen>
#include <QStringList>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include <qwt_legend.h>
#include <qwt_legend_label.h>
#include <qwt_picker_machine.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_magnifier.h>
#include <qwt_plot_marker.h>
#include <qwt_plot_panner.h>
#include <qwt_plot_picker.h>
#include <qwt_plot_textlabel.h>
#include <qwt_scale_map.h>
#include <qwt_series_data.h>
#include <qwt_text.h>

namespace rrf::gui {
namespace live_plot_detail {

// The curve's points, read in place from the decimator's output (SI) and scaled to display units.
class DecimatedSeries final : public QwtSeriesData<QPointF> {
 public:
  DecimatedSeries(const Polyline* line, double scale) : line_(line), scale_(scale) {}
  size_t size() const override { return line_->size(); }
  QPointF sample(size_t i) const override { return {line_->t[i], line_->v[i] * scale_}; }
  QRectF boundingRect() const override { return d_boundingRect; }
  void setBoundingRect(const QRectF& r) { d_boundingRect = r; }

 private:
  const Polyline* line_;
  double scale_;
};

// Wheel (and +/- key) zoom; tells the plot, which stops following.
class ViewMagnifier final : public QwtPlotMagnifier {
 public:
  explicit ViewMagnifier(LivePlot* plot) : QwtPlotMagnifier(plot->canvas()), plot_(plot) {
    setMouseButton(Qt::NoButton);  // no drag zoom: left drag pans, clicks set the cursors
  }
  // Zooms for a wheel event over the canvas, as the magnifier's own filter would. False when this
  // wheel does not zoom (magnifier off, other modifiers): the event then is not this plot's.
  bool zoomFor(QWheelEvent* event) {
    if (!isEnabled() || event->modifiers() != wheelModifiers() || event->angleDelta().y() == 0) return false;
    widgetWheelEvent(event);
    return true;
  }

 protected:
  void rescale(double factor) override {
    QwtPlotMagnifier::rescale(factor);
    plot_->userChangedView();
  }

 private:
  LivePlot* plot_;
};

// The readout under the mouse: each curve's value at the cursor time, from the model.
class ValueTracker final : public QwtPlotPicker {
 public:
  explicit ValueTracker(LivePlot* plot)
      : QwtPlotPicker(QwtPlot::xBottom, QwtPlot::yLeft, QwtPicker::NoRubberBand, QwtPicker::AlwaysOn, plot->canvas()),
        plot_(plot) {
    setStateMachine(new QwtPickerTrackerMachine);
  }
  // Redraws the tracker: the data under a still mouse changes while streaming.
  void refreshDisplay() { updateDisplay(); }

 protected:
  QwtText trackerTextF(const QPointF& pos) const override {
    QwtText text(plot_->trackerTextAt(pos.x()));
    text.setRenderFlags(Qt::AlignLeft | Qt::AlignTop);
    text.setBackgroundBrush(QBrush(QColor(255, 255, 255, 220)));
    return text;
  }

 private:
  const LivePlot* plot_;
};

}  // namespace live_plot_detail

namespace {

QString number(double v, int decimals) { return QString::number(v, 'f', decimals); }

QString defaultLabel(rrf::Joint joint, PlotChannel channel) {
  const std::string_view j = rrf::jointName(joint);
  return QStringLiteral("%1 %2").arg(QString::fromLatin1(j.data(), static_cast<int>(j.size())),
                                     QString::fromLatin1(PlotDataModel::channelName(channel)));
}

// The word for a unit on the y axis title.
QString quantityOf(PlotChannel c) {
  switch (c) {
    case PlotChannel::RefAngle:
    case PlotChannel::Angle:
    case PlotChannel::Error:
      return QStringLiteral("angle");
    case PlotChannel::TorqueCmd:
    case PlotChannel::TorqueRef:
    case PlotChannel::JointTorque:
      return QStringLiteral("torque");
    case PlotChannel::SpeedLimit:
      return QStringLiteral("speed");
    default:
      return QString::fromLatin1(PlotDataModel::channelName(c));
  }
}

}  // namespace

LivePlot::LivePlot(const PlotDataModel& model, QWidget* parent) : QwtPlot(parent), model_(model) {
  setAutoReplot(false);
  setCanvasBackground(QBrush(Qt::white));
  setAxisTitle(QwtPlot::xBottom, QStringLiteral("time (s)"));
  setAxisScale(QwtPlot::xBottom, view_t0_, view_t1_);
  setAxisScale(QwtPlot::yLeft, y_lo_, y_hi_);

  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(215, 215, 215), 0.0, Qt::DotLine);
  grid->attach(this);

  legend_ = new QwtLegend;
  legend_->setDefaultItemMode(QwtLegendData::Checkable);
  insertLegend(legend_, QwtPlot::BottomLegend);
  connect(legend_, &QwtLegend::checked, this, &LivePlot::onLegendChecked);

  panner_ = new QwtPlotPanner(canvas());
  panner_->setMouseButton(Qt::LeftButton);
  connect(panner_, &QwtPanner::panned, this, [this](int, int) { userChangedView(); });
  magnifier_ = new live_plot_detail::ViewMagnifier(this);
  tracker_ = new live_plot_detail::ValueTracker(this);

  const auto makeMarker = [this](const QString& name, const QColor& color) {
    auto* m = new QwtPlotMarker(name);
    m->setLineStyle(QwtPlotMarker::VLine);
    m->setLinePen(color, 0.0, Qt::DashLine);
    QwtText label(name);
    label.setColor(color);
    m->setLabel(label);
    m->setLabelAlignment(Qt::AlignBottom | Qt::AlignRight);  // the readout is at the top
    m->setItemAttribute(QwtPlotItem::Legend, false);
    m->setVisible(false);
    m->attach(this);
    return m;
  };
  marker_a_ = makeMarker(QStringLiteral("A"), QColor(200, 0, 0));
  marker_b_ = makeMarker(QStringLiteral("B"), QColor(0, 0, 200));
  readout_label_ = new QwtPlotTextLabel;
  readout_label_->setMargin(6);
  readout_label_->attach(this);

  context_menu_ = new QMenu(this);
  QAction* follow = context_menu_->addAction(tr("Follow newest data (double-click, Home)"));
  follow->setObjectName(QStringLiteral("action-follow-latest"));
  connect(follow, &QAction::triggered, this, &LivePlot::followLatest);
  QAction* clear = context_menu_->addAction(tr("Clear A/B cursors (Delete)"));
  clear->setObjectName(QStringLiteral("action-clear-cursors"));
  connect(clear, &QAction::triggered, this, &LivePlot::clearCursors);
  connect(context_menu_, &QMenu::aboutToShow, this, [this, follow, clear] {
    follow->setEnabled(paused_ || !autoscale_y_);
    clear->setEnabled(cursor_a_ || cursor_b_);
  });
  canvas()->setContextMenuPolicy(Qt::CustomContextMenu);
  connect(canvas(), &QWidget::customContextMenuRequested, this,
          [this](const QPoint& pos) { context_menu_->popup(canvas()->mapToGlobal(pos)); });
  canvas()->setFocusPolicy(Qt::StrongFocus);  // a click gives the canvas the keys (Home, Delete, +/-)
  setToolTip(
      tr("Wheel over the curves: zoom this plot. Drag: pan. Either stops following the newest data.\n"
         "Double-click or Home: follow the newest data again, with autoscale.\n"
         "Click: cursor A; Shift+click: cursor B. Delete or right-click > Clear A/B cursors: remove them."));

  canvas()->installEventFilter(this);  // after the panner and pickers: sees the clicks first
  updateYAxisTitle();
}

LivePlot::~LivePlot() {
  // What calls back into this plot goes first, then the curves, whose series read curves_.
  canvas()->removeEventFilter(this);
  delete tracker_;
  delete magnifier_;
  delete panner_;
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
}

std::size_t LivePlot::addCurve(rrf::Joint joint, PlotChannel channel, const QString& label, const QColor& color) {
  auto c = std::make_unique<Curve>();
  c->joint = joint;
  c->channel = channel;
  c->label = label.isEmpty() ? defaultLabel(joint, channel) : label;
  c->line.reserve(4 * 4096);
  c->item = new QwtPlotCurve(c->label);
  c->item->setPen(color, 0.0);
  c->item->setRenderHint(QwtPlotItem::RenderAntialiased, false);
  c->item->setPaintAttribute(QwtPlotCurve::ClipPolygons, true);
  c->series = new live_plot_detail::DecimatedSeries(&c->line, PlotDataModel::displayScale(channel));
  c->item->setData(c->series);  // the item owns the series
  c->item->attach(this);
  if (auto* w = qobject_cast<QwtLegendLabel*>(legend_->legendWidget(itemToInfo(c->item)))) w->setChecked(true);
  curves_.push_back(std::move(c));
  updateYAxisTitle();
  touch();
  return curves_.size() - 1;
}

const QwtPlotCurve* LivePlot::curve(std::size_t index) const {
  return index < curves_.size() ? curves_[index]->item : nullptr;
}

void LivePlot::setCurveVisible(std::size_t index, bool visible) {
  if (index >= curves_.size()) return;
  QwtPlotCurve* item = curves_[index]->item;
  item->setVisible(visible);
  if (auto* w = qobject_cast<QwtLegendLabel*>(legend_->legendWidget(itemToInfo(item)))) w->setChecked(visible);
  updateCursors();
  touch();
}

void LivePlot::onLegendChecked(const QVariant& item_info, bool on, int /*index*/) {
  QwtPlotItem* item = infoToItem(item_info);
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    if (curves_[i]->item == item) setCurveVisible(i, on);
  }
}

void LivePlot::setWindowSeconds(double seconds) {
  if (!std::isfinite(seconds)) return;
  window_s_ = std::clamp(seconds, kMinWindowS, kMaxWindowS);
  touch();
}

void LivePlot::setPaused(bool paused) {
  if (paused == paused_) return;
  paused_ = paused;
  touch();
  Q_EMIT pausedChanged(paused_);
}

void LivePlot::followLatest() {
  setAutoscaleY(true);
  setPaused(false);
  touch();
}

void LivePlot::setAutoscaleY(bool on) {
  if (on == autoscale_y_) return;
  autoscale_y_ = on;
  touch();
  Q_EMIT autoscaleYChanged(autoscale_y_);
}

void LivePlot::setYRange(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return;
  y_lo_ = lo;
  y_hi_ = hi;
  setAxisScale(QwtPlot::yLeft, y_lo_, y_hi_);
  setAutoscaleY(false);
  touch();
}

void LivePlot::setYAxisTitle(const QString& title) {
  custom_y_title_ = title;
  updateYAxisTitle();
}

void LivePlot::updateYAxisTitle() {
  if (!custom_y_title_.isEmpty()) {
    setAxisTitle(QwtPlot::yLeft, custom_y_title_);
    return;
  }
  // One "quantity (unit)" per distinct unit, in the order the curves were added.
  QStringList units;
  QStringList parts;
  for (const auto& c : curves_) {
    const QString unit = QString::fromLatin1(PlotDataModel::displayUnit(c->channel));
    if (units.contains(unit)) continue;
    units << unit;
    parts << QStringLiteral("%1 (%2)").arg(quantityOf(c->channel), unit);
  }
  setAxisTitle(QwtPlot::yLeft, parts.isEmpty() ? QStringLiteral("value") : parts.join(QStringLiteral(" / ")));
}

void LivePlot::userChangedView() {
  // The magnifier or the panner has set the axes (and replotted): that is the view now, held.
  const QwtInterval x = axisInterval(QwtPlot::xBottom);
  const QwtInterval y = axisInterval(QwtPlot::yLeft);
  view_t0_ = x.minValue();
  view_t1_ = x.maxValue();
  y_lo_ = y.minValue();
  y_hi_ = y.maxValue();
  setAutoscaleY(false);
  setPaused(true);
  touch();
}

void LivePlot::refresh() {
  // The visible range.
  double t0 = view_t0_;
  double t1 = view_t1_;
  if (!paused_) {
    t1 = model_.empty() ? window_s_ : model_.latestT();
    t0 = t1 - window_s_;
  }
  const int canvas_width = canvas()->contentsRect().width();
  const std::size_t columns = static_cast<std::size_t>(std::max(canvas_width, 1));

  // Nothing to redo when neither the view nor the data in it changed: the newest and oldest times
  // matter only while they lie inside the range (one point beyond is drawn either side).
  const RefreshKey key{t0,
                       t1,
                       columns,
                       model_.empty() ? -std::numeric_limits<double>::infinity() : std::min(model_.latestT(), t1),
                       model_.empty() ? std::numeric_limits<double>::infinity() : std::max(model_.earliestT(), t0),
                       generation_};
  if (last_key_ && *last_key_ == key) return;
  last_key_ = key;
  view_t0_ = t0;
  view_t1_ = t1;

  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (const auto& c : curves_) {
    if (!c->item->isVisible()) {
      c->line.clear();
      c->series->setBoundingRect(QRectF(0.0, 0.0, -1.0, -1.0));
      continue;
    }
    decimateMinMax(model_.buffer(c->joint, c->channel), t0, t1, columns, c->line);
    // The bounds of the visible points, in display units.
    const double scale = PlotDataModel::displayScale(c->channel);
    double c_lo = std::numeric_limits<double>::infinity();
    double c_hi = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < c->line.size(); ++i) {
      if (c->line.t[i] < t0 || c->line.t[i] > t1) continue;
      const double v = c->line.v[i] * scale;
      if (!std::isfinite(v)) continue;
      c_lo = std::min(c_lo, v);
      c_hi = std::max(c_hi, v);
    }
    if (c_lo <= c_hi) {
      c->series->setBoundingRect(QRectF(QPointF(t0, c_lo), QPointF(t1, c_hi)));
      lo = std::min(lo, c_lo);
      hi = std::max(hi, c_hi);
    } else {
      c->series->setBoundingRect(QRectF(0.0, 0.0, -1.0, -1.0));
    }
    c->item->itemChanged();
  }
  if (autoscale_y_ && lo <= hi) autoscale(lo, hi);

  setAxisScale(QwtPlot::xBottom, t0, t1);
  setAxisScale(QwtPlot::yLeft, y_lo_, y_hi_);
  updateCursors();
  replot();
  tracker_->refreshDisplay();
}

void LivePlot::autoscale(double lo, double hi) {
  double pad = 0.05 * (hi - lo);
  if (!(pad > 0.0)) pad = std::abs(hi) > 0.0 ? 0.1 * std::abs(hi) : 1.0;  // a flat line
  const double want_lo = lo - pad;
  const double want_hi = hi + pad;
  // Hysteresis: keep the current range while it holds the data and the data fills over half of it.
  const bool holds = y_lo_ <= want_lo && want_hi <= y_hi_;
  const bool filled = (want_hi - want_lo) > 0.5 * (y_hi_ - y_lo_);
  if (holds && filled) return;
  y_lo_ = want_lo;
  y_hi_ = want_hi;
}

void LivePlot::setCursorA(double t_s) {
  if (!std::isfinite(t_s)) return;
  cursor_a_ = t_s;
  updateCursors();
  touch();
  Q_EMIT cursorsChanged();
}

void LivePlot::setCursorB(double t_s) {
  if (!std::isfinite(t_s)) return;
  cursor_b_ = t_s;
  updateCursors();
  touch();
  Q_EMIT cursorsChanged();
}

void LivePlot::clearCursors() {
  cursor_a_.reset();
  cursor_b_.reset();
  updateCursors();
  touch();
  Q_EMIT cursorsChanged();
}

void LivePlot::updateCursors() {
  marker_a_->setVisible(cursor_a_.has_value());
  if (cursor_a_) marker_a_->setXValue(*cursor_a_);
  marker_b_->setVisible(cursor_b_.has_value());
  if (cursor_b_) marker_b_->setXValue(*cursor_b_);
  QwtText text(cursorReadout());
  text.setRenderFlags(Qt::AlignLeft | Qt::AlignTop);
  text.setBackgroundBrush(QBrush(QColor(255, 255, 255, 220)));
  readout_label_->setText(text);
}

std::optional<double> LivePlot::displayValueAt(std::size_t index, double t_s) const {
  if (index >= curves_.size() || !std::isfinite(t_s)) return std::nullopt;
  const Curve& c = *curves_[index];
  const SignalBuffer& b = model_.buffer(c.joint, c.channel);
  if (b.empty()) return std::nullopt;
  const double tolerance = 0.5 / model_.rateHz();
  if (t_s < b.earliestT() - tolerance || t_s > b.latestT() + tolerance) return std::nullopt;
  return PlotDataModel::toDisplay(c.channel, b.v(b.nearestIndex(t_s)));
}

QString LivePlot::formatValue(const Curve& c, double display_value) const {
  const QString unit = QString::fromLatin1(PlotDataModel::displayUnit(c.channel));
  const QString value =
      PlotDataModel::isAngle(c.channel) ? number(display_value, 3) : QString::number(display_value, 'g', 5);
  return unit == QLatin1String("1") ? value : QStringLiteral("%1 %2").arg(value, unit);
}

QString LivePlot::trackerTextAt(double t_s) const {
  QStringList lines;
  lines << QStringLiteral("t = %1 s").arg(number(t_s, 3));
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    const Curve& c = *curves_[i];
    if (!c.item->isVisible()) continue;
    const std::optional<double> v = displayValueAt(i, t_s);
    lines << QStringLiteral("%1: %2").arg(c.label, v ? formatValue(c, *v) : QStringLiteral("-"));
  }
  return lines.join(QLatin1Char('\n'));
}

QString LivePlot::cursorReadout() const {
  if (!cursor_a_ && !cursor_b_) return {};
  QStringList lines;
  if (cursor_a_ && cursor_b_) {
    lines << QStringLiteral("A %1 s  B %2 s  dt = %3 s")
                 .arg(number(*cursor_a_, 3), number(*cursor_b_, 3), number(*cursor_b_ - *cursor_a_, 3));
  } else {
    lines << QStringLiteral("%1 %2 s").arg(cursor_a_ ? QStringLiteral("A") : QStringLiteral("B"),
                                           number(cursor_a_ ? *cursor_a_ : *cursor_b_, 3));
  }
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    const Curve& c = *curves_[i];
    if (!c.item->isVisible()) continue;
    QString text = QStringLiteral("-");
    if (cursor_a_ && cursor_b_) {
      const std::optional<double> a = displayValueAt(i, *cursor_a_);
      const std::optional<double> b = displayValueAt(i, *cursor_b_);
      if (a && b) text = QStringLiteral("d = ") + formatValue(c, *b - *a);
    } else if (const std::optional<double> v = displayValueAt(i, cursor_a_ ? *cursor_a_ : *cursor_b_)) {
      text = formatValue(c, *v);
    }
    lines << QStringLiteral("%1: %2").arg(c.label, text);
  }
  return lines.join(QLatin1Char('\n'));
}

bool LivePlot::eventFilter(QObject* watched, QEvent* event) {
  if (watched == canvas() && canvasEvent(event)) return true;
  return QwtPlot::eventFilter(watched, event);
}

bool LivePlot::canvasEvent(QEvent* event) {
  const auto isOurKey = [](const QEvent* e) {
    const int key = static_cast<const QKeyEvent*>(e)->key();
    return key == Qt::Key_Home || key == Qt::Key_Delete;
  };
  switch (event->type()) {
    case QEvent::Wheel:
      // This filter runs before the magnifier's: zoom here and consume the event, so that it does not
      // travel on to a scroll area around the plot and scroll the page as well.
      if (!magnifier_->zoomFor(static_cast<QWheelEvent*>(event))) return false;
      event->accept();
      return true;
    case QEvent::ShortcutOverride:  // the canvas has focus: its keys are not shortcuts elsewhere
      if (!isOurKey(event)) return false;
      event->accept();
      return true;
    case QEvent::KeyPress:
      if (!isOurKey(event)) return false;
      if (static_cast<QKeyEvent*>(event)->key() == Qt::Key_Home)
        followLatest();
      else
        clearCursors();
      event->accept();
      return true;
    case QEvent::MouseButtonDblClick: {
      if (static_cast<QMouseEvent*>(event)->button() != Qt::LeftButton) return false;
      press_pending_ = false;
      // The double-click's first click has set cursor A: put the cursors back as they were.
      if (click_set_cursor_ && (cursor_a_ != cursor_a_before_click_ || cursor_b_ != cursor_b_before_click_)) {
        cursor_a_ = cursor_a_before_click_;
        cursor_b_ = cursor_b_before_click_;
        updateCursors();
        Q_EMIT cursorsChanged();
      }
      click_set_cursor_ = false;
      followLatest();
      event->accept();
      return true;
    }
    case QEvent::MouseButtonPress: {
      const auto* me = static_cast<QMouseEvent*>(event);
      press_pending_ = me->button() == Qt::LeftButton;
      press_pos_ = me->pos();
      press_shift_ = (me->modifiers() & Qt::ShiftModifier) != 0;
      click_set_cursor_ = false;  // a new click, not the second of a double-click
      return false;               // the panner sees it too
    }
    case QEvent::MouseButtonRelease: {
      if (!press_pending_) return false;
      const auto* me = static_cast<QMouseEvent*>(event);
      press_pending_ = false;
      // A click, not a drag (a drag pans).
      if (me->button() == Qt::LeftButton &&
          (me->pos() - press_pos_).manhattanLength() <= QApplication::startDragDistance()) {
        cursor_a_before_click_ = cursor_a_;
        cursor_b_before_click_ = cursor_b_;
        click_set_cursor_ = true;
        const double t = invTransform(QwtPlot::xBottom, me->pos().x());
        if (press_shift_) {
          setCursorB(t);
        } else {
          setCursorA(t);
        }
      }
      return false;
    }
    default:
      return false;
  }
}

}  // namespace rrf::gui
