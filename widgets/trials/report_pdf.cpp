#include "trials/report_pdf.hpp"

#include <QAbstractTextDocumentLayout>
#include <QBuffer>
#include <QPageLayout>
#include <QPainter>
#include <QPdfWriter>
#include <QTextDocument>
#include <algorithm>

#include "trials/plot_export.hpp"

namespace rrf::gui {

std::vector<PdfPlotSlot> layoutPdfPlots(std::size_t plot_count, const PdfPlotLayout& l) {
  const int per_page = std::max(1, l.plots_per_page);
  const double w = l.content_px.width();
  // Each slot: heading + plot; gaps between slots.
  const double slot_h = (l.content_px.height() - l.gap_px * (per_page - 1)) / per_page;
  const double plot_h = std::max(0.0, slot_h - l.heading_px);
  std::vector<PdfPlotSlot> out;
  for (std::size_t i = 0; i < plot_count; ++i) {
    const int k = static_cast<int>(i) % per_page;
    PdfPlotSlot s;
    s.page = static_cast<int>(i) / per_page;
    const double top = k * (slot_h + l.gap_px);
    s.heading = QRectF(0.0, top, w, l.heading_px);
    s.plot = QRectF(0.0, top + l.heading_px, w, plot_h);
    out.push_back(s);
  }
  return out;
}

PdfReport renderPdfReport(const QString& title, const QString& html, const std::vector<PdfReportPlot>& plots,
                          int plots_per_page) {
  PdfReport report;
  QBuffer buffer(&report.bytes);
  buffer.open(QIODevice::WriteOnly);
  QPdfWriter pdf(&buffer);
  pdf.setResolution(kPdfReportDpi);
  pdf.setPageLayout(QPageLayout(QPageSize(QPageSize::A4), QPageLayout::Landscape, QMarginsF(12.7, 12.7, 12.7, 12.7),
                                QPageLayout::Millimeter));
  pdf.setTitle(title);
  pdf.setCreator(QStringLiteral("RRF Workbench"));
  const QSizeF content(pdf.width(), pdf.height());  // the paint area inside the margins, in device pixels

  QPainter painter(&pdf);
  // The comparison: QTextDocument paginates it to the content size; each page drawn in turn.
  QTextDocument doc;
  doc.documentLayout()->setPaintDevice(&pdf);  // lay out at the PDF's resolution, not the screen's
  doc.setHtml(html);
  doc.setPageSize(content);
  report.table_pages = doc.pageCount();
  for (int i = 0; i < report.table_pages; ++i) {
    if (i > 0) pdf.newPage();
    painter.save();
    painter.translate(0.0, -i * content.height());
    doc.drawContents(&painter, QRectF(0.0, i * content.height(), content.width(), content.height()));
    painter.restore();
  }

  PdfPlotLayout layout;
  layout.content_px = content;
  layout.plots_per_page = plots_per_page;
  const std::vector<PdfPlotSlot> slots = layoutPdfPlots(plots.size(), layout);
  QFont heading_font = painter.font();
  heading_font.setPointSizeF(12.0);
  heading_font.setBold(true);
  int page = -1;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const PdfPlotSlot& s = slots[i];
    if (s.page != page) {
      if (report.table_pages > 0 || page >= 0) pdf.newPage();
      page = s.page;
      ++report.plot_pages;
    }
    painter.setFont(heading_font);
    painter.setPen(Qt::black);
    painter.drawText(s.heading, Qt::AlignLeft | Qt::AlignVCenter, plots[i].heading);
    if (plots[i].plot) renderPlotInto(*plots[i].plot, painter, s.plot);
  }
  painter.end();
  return report;
}

}  // namespace rrf::gui
