#pragma once
// The Trials view's PDF report: the comparison (HTML laid out by QTextDocument, page after page), then
// the plots, each under its heading, plots_per_page to a page, drawn as vectors straight into the PDF
// at kPdfReportDpi - so their tick labels print at the plots' own font size (9 pt on the screen font
// is 9 pt on paper) instead of a screenshot scaled down to the page.
//
// layoutPdfPlots is the page layout on its own (pure), so it can be checked without rendering.
#include <QByteArray>
#include <QRectF>
#include <QSizeF>
#include <QString>
#include <vector>

class QwtPlot;

namespace rrf::gui {

inline constexpr int kPdfReportDpi = 96;  // 1 px of the layout = 1/96 in, as on a 96 dpi screen

struct PdfPlotLayout {
  QSizeF content_px;         // the page's paintable area (inside the margins), at kPdfReportDpi
  int plots_per_page = 2;    // >= 1
  double heading_px = 30.0;  // the heading's line above each plot
  double gap_px = 16.0;      // between one plot and the next heading
};

struct PdfPlotSlot {
  int page = 0;  // 0-based among the plot pages
  QRectF heading;
  QRectF plot;
};

// One slot per plot, in order: plots_per_page to a page, stacked top to bottom, each the full content
// width, the heights shared equally.
std::vector<PdfPlotSlot> layoutPdfPlots(std::size_t plot_count, const PdfPlotLayout& layout);

struct PdfReportPlot {
  QString heading;
  const QwtPlot* plot = nullptr;
};

struct PdfReport {
  QByteArray bytes;
  int table_pages = 0;  // pages of the comparison text
  int plot_pages = 0;
};

// A4 landscape, 12.7 mm margins. The plots must stay alive while this runs (GUI thread).
PdfReport renderPdfReport(const QString& title, const QString& html, const std::vector<PdfReportPlot>& plots,
                          int plots_per_page = 2);

}  // namespace rrf::gui
