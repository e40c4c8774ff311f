#pragma once
// Writing a plot (any QwtPlot) to a file as PNG, SVG or PDF through QwtPlotRenderer, and writing bytes
// to a file so that a failure says which file and why. The file is written through QSaveFile: a failed
// export leaves an existing file as it was.
#include <QByteArray>
#include <QSize>
#include <QString>
#include <optional>

class QPainter;
class QRectF;
class QwtPlot;

namespace rrf::gui {

enum class PlotFileFormat { Png, Svg, Pdf };

// "png" | "svg" | "pdf" (lower case), the file suffix.
QString plotFileSuffix(PlotFileFormat f);
// From a file name's suffix (case-insensitive); nothing for another suffix.
std::optional<PlotFileFormat> plotFileFormatFor(const QString& path);

// Renders the plot (title, axes, legend, canvas) at size_px (the widget's own size when empty; PNG at
// that many pixels, SVG and PDF at that size at 96 dpi) into bytes of the format.
QByteArray renderPlot(const QwtPlot& plot, PlotFileFormat format, QSize size_px = {});

// Writes the bytes to path (replacing it only once everything is written). Returns the error, naming
// the file: "could not write '/x/y.png': No space left on device".
std::optional<QString> writeFileBytes(const QString& path, const QByteArray& bytes);

// Draws the plot (white background, frame with its scales) into rect of a painter: vector output on
// a PDF or SVG painter, at the painter's resolution (fonts keep their point size).
void renderPlotInto(const QwtPlot& plot, QPainter& painter, const QRectF& rect);

// renderPlot + writeFileBytes. Returns the error; "nothing to export" for an empty rendering.
std::optional<QString> exportPlot(const QwtPlot& plot, const QString& path, PlotFileFormat format, QSize size_px = {});

}  // namespace rrf::gui
