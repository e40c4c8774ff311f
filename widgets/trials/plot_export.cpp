#include "trials/plot_export.hpp"

#include <QBuffer>
#include <QFileInfo>
#include <QImage>
#include <QPainter>
#include <QPdfWriter>
#include <QSaveFile>
#include <QSvgGenerator>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>
#include <qwt_plot_renderer.h>

namespace rrf::gui {
namespace {

constexpr int kVectorDpi = 96;

void renderInto(const QwtPlot& plot, QPainter& painter, const QRectF& rect) {
  QwtPlotRenderer renderer;
  // What is on the screen, on white paper: no widget frame, no canvas background from a style.
  renderer.setDiscardFlag(QwtPlotRenderer::DiscardBackground, false);
  renderer.setDiscardFlag(QwtPlotRenderer::DiscardCanvasBackground, false);
  renderer.setLayoutFlag(QwtPlotRenderer::FrameWithScales, true);
  painter.fillRect(rect, Qt::white);
  renderer.render(const_cast<QwtPlot*>(&plot), &painter, rect);  // render() takes a non-const plot
}

}  // namespace

void renderPlotInto(const QwtPlot& plot, QPainter& painter, const QRectF& rect) { renderInto(plot, painter, rect); }

QString plotFileSuffix(PlotFileFormat f) {
  switch (f) {
    case PlotFileFormat::Png:
      return QStringLiteral("png");
    case PlotFileFormat::Svg:
      return QStringLiteral("svg");
    case PlotFileFormat::Pdf:
      return QStringLiteral("pdf");
  }
  return {};
}

std::optional<PlotFileFormat> plotFileFormatFor(const QString& path) {
  const QString s = QFileInfo(path).suffix().toLower();
  for (PlotFileFormat f : {PlotFileFormat::Png, PlotFileFormat::Svg, PlotFileFormat::Pdf})
    if (s == plotFileSuffix(f)) return f;
  return std::nullopt;
}

QByteArray renderPlot(const QwtPlot& plot, PlotFileFormat format, QSize size_px) {
  if (size_px.isEmpty()) size_px = plot.size();
  if (size_px.isEmpty()) size_px = QSize(800, 500);
  const QRectF rect(QPointF(0, 0), QSizeF(size_px));
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  switch (format) {
    case PlotFileFormat::Png: {
      QImage image(size_px, QImage::Format_ARGB32);
      image.fill(Qt::white);
      {
        QPainter painter(&image);
        renderInto(plot, painter, rect);
      }
      image.save(&buffer, "PNG");
      break;
    }
    case PlotFileFormat::Svg: {
      QSvgGenerator svg;
      svg.setOutputDevice(&buffer);
      svg.setSize(size_px);
      svg.setViewBox(rect);
      svg.setResolution(kVectorDpi);
      svg.setTitle(plot.title().text());
      svg.setDescription(QStringLiteral("RRF Workbench plot"));
      QPainter painter(&svg);
      renderInto(plot, painter, rect);
      break;
    }
    case PlotFileFormat::Pdf: {
      QPdfWriter pdf(&buffer);
      pdf.setResolution(kVectorDpi);
      pdf.setPageMargins(QMarginsF(0, 0, 0, 0));
      // A page the size of the plot: 1 px = 1/96 in = 25.4/96 mm.
      pdf.setPageSize(QPageSize(QSizeF(size_px) * (25.4 / kVectorDpi), QPageSize::Millimeter));
      pdf.setTitle(plot.title().text());
      pdf.setCreator(QStringLiteral("RRF Workbench"));
      QPainter painter(&pdf);
      renderInto(plot, painter, QRectF(painter.viewport()));
      break;
    }
  }
  return bytes;
}

std::optional<QString> writeFileBytes(const QString& path, const QByteArray& bytes) {
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly)) return QObject::tr("could not write '%1': %2").arg(path, file.errorString());
  if (file.write(bytes) != bytes.size()) {
    const QString why = file.errorString();
    file.cancelWriting();
    return QObject::tr("could not write '%1': %2").arg(path, why);
  }
  if (!file.commit()) return QObject::tr("could not write '%1': %2").arg(path, file.errorString());
  return std::nullopt;
}

std::optional<QString> exportPlot(const QwtPlot& plot, const QString& path, PlotFileFormat format, QSize size_px) {
  const QByteArray bytes = renderPlot(plot, format, size_px);
  if (bytes.isEmpty()) return QObject::tr("could not write '%1': nothing was rendered").arg(path);
  return writeFileBytes(path, bytes);
}

}  // namespace rrf::gui
