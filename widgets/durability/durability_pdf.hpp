#pragma once
// The footwear report as a PDF: the report's HTML (footwear/durability_report.hpp) laid out by
// QTextDocument, which does not draw inline SVG, so the HTML's SVG trend plots are left out of the text
// and drawn by Qwt on their own pages instead (trials/report_pdf.hpp's layout, two plots to a page):
// bending stiffness, energy loop, peak torque and contact command RMS against the cycle number.
#include <QByteArray>
#include <QString>

#include "footwear/durability_report.hpp"

namespace rrf::gui {

// The HTML without its <svg> elements.
QString stripSvg(const QString& html);
// The PDF's bytes. GUI thread.
QByteArray durabilityPdf(const DurabilityReportData& data);

}  // namespace rrf::gui
