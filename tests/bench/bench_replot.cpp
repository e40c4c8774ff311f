// Cost of one live-plot frame: 8 curves of 1 kHz data over a 10 s window on a 1200 x 400 plot,
// refresh() (visible range, min/max decimation, replot) and the painting, forced by rendering the
// plot into a QImage each frame. Offscreen platform: no display needed.
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QImage>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "plot/live_plot.hpp"
#include "plot/min_max_decimator.hpp"
#include "plot/plot_data_model.hpp"

#include <qwt_plot_curve.h>
#include <qwt_plot_renderer.h>

namespace {

using rrf::Joint;
using rrf::gui::LivePlot;
using rrf::gui::PlotChannel;
using rrf::gui::PlotDataModel;

constexpr double kRateHz = 1000.0;
constexpr int kWidth = 1200;
constexpr int kHeight = 400;
constexpr std::size_t kFrameSamples = 33;  // one 30 Hz frame of 1 kHz samples

// Synthetic engine output: a gait-rate sine with sensor noise on every plotted signal.
class Feeder {
 public:
  void feed(PlotDataModel& model, std::size_t n) {
    batch_.resize(n);
    for (auto& s : batch_) {
      s.cycle = cycle_++;
      s.t_s = static_cast<double>(s.cycle) / kRateHz;
      s.state = rrf::EngineState::Running;
      const double phase = 2.0 * std::numbers::pi * 1.157 * s.t_s;
      for (std::size_t j = 0; j < rrf::kJointCount; ++j) {
        rrf::AxisSample& a = s.axes[j];
        a.ref_angle_rad = 0.44 * std::sin(phase + static_cast<double>(j));
        a.joint_angle_rad = a.ref_angle_rad + 0.01 * noise();
        a.error_rad = a.joint_angle_rad - a.ref_angle_rad;
        a.torque_cmd_Nm = 4.0 * std::cos(phase) + 0.5 * noise();
      }
    }
    model.onSamples(batch_.data(), batch_.size());
  }

 private:
  double noise() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state_ >> 11) / static_cast<double>(1ULL << 53) - 0.5;
  }
  std::uint64_t cycle_ = 0;
  std::uint64_t state_ = 42;
  std::vector<rrf::EngineSample> batch_;
};

void addEightCurves(LivePlot& plot) {
  const PlotChannel channels[] = {PlotChannel::RefAngle, PlotChannel::Angle, PlotChannel::Error,
                                  PlotChannel::TorqueCmd};
  const QColor colors[] = {Qt::blue, Qt::darkBlue, Qt::darkGreen, Qt::darkCyan,
                           Qt::red,  Qt::darkRed,  Qt::magenta,   Qt::darkYellow};
  int k = 0;
  for (Joint j : rrf::kAllJoints) {
    for (PlotChannel c : channels) plot.addCurve(j, c, QString(), colors[k++]);
  }
}

// The figure: ms per frame of refresh() + painting the whole plot into an image.
void BM_RefreshAndPaint(benchmark::State& state) {
  PlotDataModel model(kRateHz);
  Feeder feeder;
  feeder.feed(model, 20'000);
  LivePlot plot(model);
  addEightCurves(plot);
  plot.setWindowSeconds(10.0);
  plot.resize(kWidth, kHeight);
  plot.show();
  QApplication::processEvents();
  QImage image(plot.size(), QImage::Format_ARGB32_Premultiplied);
  std::size_t points = 0;
  for (auto _ : state) {
    feeder.feed(model, kFrameSamples);
    plot.refresh();
    plot.render(&image);  // what a repaint does: canvas (curves), axes, legend
    benchmark::DoNotOptimize(image.constBits());
    points = 0;
    for (std::size_t i = 0; i < plot.curveCount(); ++i) points += plot.curve(i)->dataSize();
  }
  state.counters["points_drawn"] = static_cast<double>(points);
  state.counters["canvas_px"] = plot.canvas()->contentsRect().width();
}
BENCHMARK(BM_RefreshAndPaint)->Unit(benchmark::kMillisecond)->UseRealTime();

// refresh() alone: range, decimation, scales (the replot's paint is deferred to the event loop here).
void BM_RefreshOnly(benchmark::State& state) {
  PlotDataModel model(kRateHz);
  Feeder feeder;
  feeder.feed(model, 20'000);
  LivePlot plot(model);
  addEightCurves(plot);
  plot.resize(kWidth, kHeight);
  plot.show();
  QApplication::processEvents();
  for (auto _ : state) {
    feeder.feed(model, kFrameSamples);
    plot.refresh();
  }
}
BENCHMARK(BM_RefreshOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

// The decimation of 8 x 10,000 points for 1200 columns, on its own.
void BM_Decimate8Curves(benchmark::State& state) {
  PlotDataModel model(kRateHz);
  Feeder feeder;
  feeder.feed(model, 20'000);
  rrf::gui::Polyline out;
  for (auto _ : state) {
    const double t1 = model.latestT();
    for (Joint j : rrf::kAllJoints) {
      for (PlotChannel c : {PlotChannel::RefAngle, PlotChannel::Angle, PlotChannel::Error, PlotChannel::TorqueCmd}) {
        rrf::gui::decimateMinMax(model.buffer(j, c), t1 - 10.0, t1, kWidth, out);
        benchmark::DoNotOptimize(out.t.data());
      }
    }
  }
}
BENCHMARK(BM_Decimate8Curves)->Unit(benchmark::kMillisecond)->UseRealTime();

// For comparison: painting the same 8 curves undecimated (10,000 points each) with plain Qwt curves.
void BM_PaintUndecimated(benchmark::State& state) {
  PlotDataModel model(kRateHz);
  Feeder feeder;
  feeder.feed(model, 20'000);
  QwtPlot plot;
  plot.setAutoReplot(false);
  std::vector<std::vector<double>> xs;
  std::vector<std::vector<double>> ys;
  for (Joint j : rrf::kAllJoints) {
    for (PlotChannel c : {PlotChannel::RefAngle, PlotChannel::Angle, PlotChannel::Error, PlotChannel::TorqueCmd}) {
      const auto& b = model.buffer(j, c);
      const auto [first, last] = b.indexRange(model.latestT() - 10.0, model.latestT() + 1.0);
      std::vector<double> x;
      std::vector<double> y;
      for (std::size_t i = first; i < last; ++i) {
        x.push_back(b.t(i));
        y.push_back(PlotDataModel::toDisplay(c, b.v(i)));
      }
      auto* curve = new QwtPlotCurve;
      curve->setRawSamples(x.data(), y.data(), static_cast<int>(x.size()));
      curve->attach(&plot);
      xs.push_back(std::move(x));
      ys.push_back(std::move(y));
    }
  }
  plot.resize(kWidth, kHeight);
  plot.show();
  QApplication::processEvents();
  QImage image(plot.size(), QImage::Format_ARGB32_Premultiplied);
  for (auto _ : state) {
    plot.replot();
    plot.render(&image);
    benchmark::DoNotOptimize(image.constBits());
  }
}
BENCHMARK(BM_PaintUndecimated)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
