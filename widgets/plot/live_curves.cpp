#include "plot/live_curves.hpp"

#include <QColor>
#include <QObject>

namespace rrf::gui {

void addLiveCurves(const std::array<LivePlot*, 5>& plots) {
  const QColor kAnkle(0x1f, 0x77, 0xb4), kAnkleRef(0x9e, 0xc6, 0xe8), kMtp(0xd6, 0x27, 0x28), kMtpRef(0xf2, 0xa6, 0xa6);
  plots[0]->setTitle(QObject::tr("Angle: reference vs feedback (deg)"));
  plots[0]->addCurve(Joint::Ankle, PlotChannel::RefAngle, QObject::tr("ankle ref"), kAnkleRef);
  plots[0]->addCurve(Joint::Ankle, PlotChannel::Angle, QObject::tr("ankle"), kAnkle);
  plots[0]->addCurve(Joint::Mtp, PlotChannel::RefAngle, QObject::tr("MTP ref"), kMtpRef);
  plots[0]->addCurve(Joint::Mtp, PlotChannel::Angle, QObject::tr("MTP"), kMtp);
  plots[1]->setTitle(QObject::tr("Tracking error (deg)"));
  plots[1]->addCurve(Joint::Ankle, PlotChannel::Error, QObject::tr("ankle"), kAnkle);
  plots[1]->addCurve(Joint::Mtp, PlotChannel::Error, QObject::tr("MTP"), kMtp);
  plots[2]->setTitle(QObject::tr("Torque command u_c (N m)"));
  plots[2]->addCurve(Joint::Ankle, PlotChannel::TorqueCmd, QObject::tr("ankle"), kAnkle);
  plots[2]->addCurve(Joint::Mtp, PlotChannel::TorqueCmd, QObject::tr("MTP"), kMtp);
  plots[3]->setTitle(QObject::tr("Speed limit u_V (motor rad/s)"));
  plots[3]->addCurve(Joint::Ankle, PlotChannel::SpeedLimit, QObject::tr("ankle"), kAnkle);
  plots[3]->addCurve(Joint::Mtp, PlotChannel::SpeedLimit, QObject::tr("MTP"), kMtp);
  plots[4]->setTitle(QObject::tr("Adaptive estimates (SI)"));
  // Short legend entries (nine curves), the units once on the axis.
  plots[4]->setYAxisTitle(QObject::tr("H^ rad/s², b^ 1/s, ψ^ N m s²/rad"));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::H, QObject::tr("ankle H^"), QColor(0x2c, 0xa0, 0x2c));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::B, QObject::tr("ankle b^"), QColor(0x94, 0x67, 0xbd));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::Psi, QObject::tr("ankle ψ^"), QColor(0x8c, 0x56, 0x4b));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::Theta1, QObject::tr("θ1^"), QColor(0xe3, 0x77, 0xc2));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::Theta2, QObject::tr("θ2^"), QColor(0x7f, 0x7f, 0x7f));
  plots[4]->addCurve(Joint::Ankle, PlotChannel::Theta3, QObject::tr("θ3^"), QColor(0xbc, 0xbd, 0x22));
  plots[4]->addCurve(Joint::Mtp, PlotChannel::H, QObject::tr("MTP H^"), QColor(0x98, 0xdf, 0x8a));
  plots[4]->addCurve(Joint::Mtp, PlotChannel::B, QObject::tr("MTP b^"), QColor(0xc5, 0xb0, 0xd5));
  plots[4]->addCurve(Joint::Mtp, PlotChannel::Psi, QObject::tr("MTP ψ^"), QColor(0xc4, 0x9c, 0x94));
}

}  // namespace rrf::gui
