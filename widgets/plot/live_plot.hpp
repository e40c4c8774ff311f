#pragma once
// A Qwt plot of some of the PlotDataModel's signals, scrolling with the stream.
//
// - refresh() (the window's timer, >= 30 Hz) recomputes the visible range, min/max-decimates each curve
//   for the canvas width into a buffer the curve reads in place, and replots once: never per sample.
//   Nothing is redone while neither the view nor its data changed (a paused view).
// - The view follows the newest data over windowSeconds(); paused, it stays where it is while data
//   keeps arriving. Wheel zoom (QwtPlotMagnifier) and left-drag pan (QwtPlotPanner) pause following.
//   The wheel over the canvas is consumed by this plot: inside a scroll area (the Live tab) it zooms
//   this plot and never also scrolls the page (over the axes and the legend it still scrolls the page).
// - Double-click on the canvas, Home with the canvas focused, or the context menu's "Follow newest
//   data" return a zoomed or panned plot to following with autoscale (followLatest()).
// - Under the mouse, a tracker shows each curve's value at the cursor time, updated while streaming.
// - A/B cursors: left click sets A, shift + left click sets B (or setCursorA/B); the readout (dt and
//   each curve's change) is drawn in the canvas and returned by cursorReadout(). Delete with the canvas
//   focused, or the context menu's (right click) "Clear A/B cursors", removes both.
// Values are SI in the model; angles are shown in degrees, torques in N m, estimates in SI.
#include <QColor>
#include <QString>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "plot/qwt_cxx20.hpp"  // before any Qwt header: makes the series headers C++20-clean

#include <qwt_plot.h>

#include "common/joint.hpp"
#include "plot/min_max_decimator.hpp"
#include "plot/plot_data_model.hpp"

class QMenu;
class QwtLegend;
class QwtPlotCurve;
class QwtPlotMarker;
class QwtPlotPanner;
class QwtPlotTextLabel;

namespace rrf::gui {

namespace live_plot_detail {
class ViewMagnifier;
class ValueTracker;
class DecimatedSeries;
}  // namespace live_plot_detail

class LivePlot : public QwtPlot {
  Q_OBJECT

 public:
  static constexpr double kMinWindowS = 2.0;
  static constexpr double kMaxWindowS = 60.0;

  // The model must outlive the plot.
  explicit LivePlot(const PlotDataModel& model, QWidget* parent = nullptr);
  ~LivePlot() override;

  // label empty: "<joint> <channel>". Returns the curve's index.
  std::size_t addCurve(rrf::Joint joint, PlotChannel channel, const QString& label, const QColor& color);
  std::size_t curveCount() const noexcept { return curves_.size(); }
  const QwtPlotCurve* curve(std::size_t index) const;
  // Shows or hides a curve (also through its checkable legend entry).
  void setCurveVisible(std::size_t index, bool visible);

  // Clamped to [kMinWindowS, kMaxWindowS].
  void setWindowSeconds(double seconds);
  double windowSeconds() const noexcept { return window_s_; }

  // Paused: the x range stays where it is. Resuming follows the newest data over windowSeconds() again.
  void setPaused(bool paused);
  bool isPaused() const noexcept { return paused_; }
  // Undoes a zoom or a pan: follows the newest data again, with the y axis on autoscale.
  void followLatest();

  // Autoscale: the y range follows the visible points (with some hysteresis, so the axis is steady).
  void setAutoscaleY(bool on);
  bool autoscaleY() const noexcept { return autoscale_y_; }
  // A fixed y range in display units (deg, N m, ...); turns autoscale off.
  void setYRange(double lo, double hi);
  // Overrides the automatic y axis title (built from the curves' units); empty: automatic again.
  void setYAxisTitle(const QString& title);

  // Recomputes the visible range, decimates every visible curve and replots once.
  void refresh();
  // The x range of the last refresh (plot time, s).
  double viewStart() const noexcept { return view_t0_; }
  double viewEnd() const noexcept { return view_t1_; }

  // Delta cursors, plot time in s.
  void setCursorA(double t_s);
  void setCursorB(double t_s);
  void clearCursors();
  std::optional<double> cursorA() const noexcept { return cursor_a_; }
  std::optional<double> cursorB() const noexcept { return cursor_b_; }
  // "A 1.000 s  B 1.500 s  dt = 0.500 s" and one line per visible curve with its change B - A in display
  // units (or its value when only one cursor is set). Empty when no cursor is set.
  QString cursorReadout() const;

  // What the mouse tracker shows at a time: "t = ... s" and each visible curve's value there.
  QString trackerTextAt(double t_s) const;
  // The canvas's right-click menu ("Follow newest data", "Clear A/B cursors"); owned by the plot.
  QMenu* contextMenu() const noexcept { return context_menu_; }
  // A curve's value nearest to t_s in display units; nothing outside its data.
  std::optional<double> displayValueAt(std::size_t index, double t_s) const;

 Q_SIGNALS:
  void pausedChanged(bool paused);
  void autoscaleYChanged(bool on);
  void cursorsChanged();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  friend class live_plot_detail::ViewMagnifier;

  struct Curve {
    rrf::Joint joint;
    PlotChannel channel;
    QString label;
    QwtPlotCurve* item = nullptr;                         // owned by the plot
    live_plot_detail::DecimatedSeries* series = nullptr;  // owned by the item
    Polyline line;                                        // the decimated points the series reads (SI values)
  };
  // What the last refresh computed from; equal keys: nothing to redo.
  struct RefreshKey {
    double t0 = 0.0;
    double t1 = 0.0;
    std::size_t columns = 0;
    double latest = 0.0;
    double earliest = 0.0;
    std::uint64_t generation = 0;
    bool operator==(const RefreshKey&) const = default;
  };

  void userChangedView();  // a zoom or a pan
  // The canvas's own input: wheel zoom, double-click, keys, cursor clicks. True: consumed.
  bool canvasEvent(QEvent* event);
  void onLegendChecked(const QVariant& item_info, bool on, int index);
  void updateYAxisTitle();
  void updateCursors();
  void autoscale(double lo, double hi);
  QString formatValue(const Curve& c, double display_value) const;
  void touch() noexcept { ++generation_; }

  const PlotDataModel& model_;
  std::vector<std::unique_ptr<Curve>> curves_;  // stable addresses: the series point at their lines
  QwtLegend* legend_ = nullptr;
  QwtPlotPanner* panner_ = nullptr;
  live_plot_detail::ViewMagnifier* magnifier_ = nullptr;
  live_plot_detail::ValueTracker* tracker_ = nullptr;
  QwtPlotMarker* marker_a_ = nullptr;
  QwtPlotMarker* marker_b_ = nullptr;
  QwtPlotTextLabel* readout_label_ = nullptr;
  QMenu* context_menu_ = nullptr;

  double window_s_ = 10.0;
  bool paused_ = false;
  bool autoscale_y_ = true;
  double view_t0_ = 0.0;
  double view_t1_ = 10.0;
  double y_lo_ = -1.0;
  double y_hi_ = 1.0;
  QString custom_y_title_;
  std::optional<double> cursor_a_;
  std::optional<double> cursor_b_;
  std::uint64_t generation_ = 1;
  std::optional<RefreshKey> last_key_;
  // The press that may become a cursor click (a press and release without a drag).
  bool press_pending_ = false;
  QPoint press_pos_;
  bool press_shift_ = false;
  // The cursors as they were before the last click set one: the first click of a double-click sets
  // cursor A, and the double-click puts it back.
  std::optional<double> cursor_a_before_click_;
  std::optional<double> cursor_b_before_click_;
  bool click_set_cursor_ = false;
};

}  // namespace rrf::gui
