// GoogleTest main for the widget tests: one QApplication for the whole run, offscreen unless the
// caller chose a platform (so the tests need no display, on CI or anywhere).
#include <gtest/gtest.h>

#include <QApplication>
#include <QTemporaryDir>

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  // The window opens its default workspace under the data location: a fresh one per run, never the
  // operator's (removed with the run).
  QTemporaryDir data_home;
  qputenv("XDG_DATA_HOME", data_home.path().toLocal8Bit());
  ::testing::InitGoogleTest(&argc, argv);
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("RRF-tests"));  // never the operator's own settings
  QApplication::setApplicationName(QStringLiteral("WorkbenchTests"));
  return RUN_ALL_TESTS();
}
