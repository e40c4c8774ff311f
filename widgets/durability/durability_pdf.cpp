#include "durability/durability_pdf.hpp"

#include <QRegularExpression>
#include <memory>
#include <vector>

#include "common/units.hpp"
#include "durability/cycle_trend_plot.hpp"
#include "footwear/cycle_trends.hpp"
#include "trials/report_pdf.hpp"

namespace rrf::gui {

QString stripSvg(const QString& html) {
  static const QRegularExpression svg(
      QStringLiteral("<svg\\b.*?</svg>"),
      QRegularExpression::DotMatchesEverythingOption | QRegularExpression::CaseInsensitiveOption);
  QString out = html;
  out.replace(svg, QString());
  return out;
}

QByteArray durabilityPdf(const DurabilityReportData& d) {
  struct Figure {
    CycleQuantity q;
    QString title, unit;
    double scale;
  };
  const Figure figures[] = {
      {CycleQuantity::BendingStiffness, QObject::tr("Bending stiffness"), QObject::tr("N m/deg"), degToRad(1.0)},
      {CycleQuantity::EnergyLoop, QObject::tr("Energy dissipated per cycle"), QObject::tr("J"), 1.0},
      {CycleQuantity::TorquePeak, QObject::tr("Peak torque"), QObject::tr("N m"), 1.0},
      {CycleQuantity::ContactCommandRms, QObject::tr("Contact command RMS (CCM health)"), QObject::tr("N m"), 1.0},
  };
  std::vector<std::unique_ptr<CycleTrendPlot>> plots;
  std::vector<PdfReportPlot> pages;
  for (const Figure& f : figures) {
    auto p = std::make_unique<CycleTrendPlot>(f.title, f.unit);
    p->resize(1000, 330);
    const std::size_t mtp = p->addSeries(QObject::tr("MTP"), QColor(0x1f, 0x77, 0xb4));
    const std::size_t ankle = p->addSeries(QObject::tr("ankle"), QColor(0xd6, 0x27, 0x28));
    for (const StoredCycle& c : d.cycles) {
      const auto x = static_cast<double>(c.metrics.index);
      p->append(mtp, x, cycleQuantityValue(c.metrics.joints[jointIndex(Joint::Mtp)], f.q) * f.scale);
      p->append(ankle, x, cycleQuantityValue(c.metrics.joints[jointIndex(Joint::Ankle)], f.q) * f.scale);
    }
    p->replot();
    pages.push_back(PdfReportPlot{QStringLiteral("%1 (%2) per cycle").arg(f.title, f.unit), p.get()});
    plots.push_back(std::move(p));
  }
  const QString html = stripSvg(QString::fromStdString(durabilityHtml({d})));
  return renderPdfReport(QObject::tr("Footwear report: %1").arg(QString::fromStdString(d.run.name)), html, pages, 2)
      .bytes;
}

}  // namespace rrf::gui
