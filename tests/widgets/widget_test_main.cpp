// GoogleTest main for the widget tests: one QApplication for the whole run, offscreen unless the
// caller chose a platform (so the tests need no display, on CI or anywhere).
#include <gtest/gtest.h>

#include <QApplication>

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  ::testing::InitGoogleTest(&argc, argv);
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("RRF-tests"));  // never the operator's own settings
  QApplication::setApplicationName(QStringLiteral("WorkbenchTests"));
  return RUN_ALL_TESTS();
}
