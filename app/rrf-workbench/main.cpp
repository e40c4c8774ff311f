// rrf-workbench: the operator workbench against the digital twin (the default rig).
//   rrf-workbench [--resources DIR] [--screenshot FILE.png --quit-after SECONDS]
// With --screenshot it arms and starts a twin trial itself, grabs the window after --quit-after
// seconds (default 3) and exits: the docs' screenshots come from it. It then also prints the frame rate
// and the GUI thread's CPU time over the run (the "under 30 % of one core" figure).
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QTimer>
#include <ctime>
#include <iostream>

#include "common/version.hpp"
#include "window/main_window.hpp"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("RRF"));
  QApplication::setApplicationName(QStringLiteral("Workbench"));
  QApplication::setApplicationVersion(QString::fromUtf8(rrf::kVersion));

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("RRF Workbench: the robotic running foot's operator workbench"));
  cli.addHelpOption();
  cli.addVersionOption();
  QCommandLineOption resources(QStringLiteral("resources"), QStringLiteral("Folder of the shipped profiles."),
                               QStringLiteral("DIR"), QStringLiteral(RRF_RESOURCES_DIR));
  QCommandLineOption shot(QStringLiteral("screenshot"),
                          QStringLiteral("Run a twin trial, save the window as PNG, exit."), QStringLiteral("FILE"));
  QCommandLineOption after(QStringLiteral("quit-after"), QStringLiteral("Seconds before the screenshot (default 3)."),
                           QStringLiteral("SECONDS"), QStringLiteral("3"));
  cli.addOptions({resources, shot, after});
  cli.process(app);

  bool ok = false;
  const double quit_after_s = cli.value(after).toDouble(&ok);
  if (!ok || quit_after_s < 0.1 || quit_after_s > 3600.0) {
    std::cerr << "rrf-workbench: --quit-after: expected seconds between 0.1 and 3600, got '"
              << cli.value(after).toStdString() << "'\n";
    return 2;
  }
  if (!QDir(cli.value(resources)).exists()) {
    std::cerr << "rrf-workbench: --resources: no such folder '" << cli.value(resources).toStdString() << "'\n";
    return 2;
  }

  rrf::gui::WorkbenchSession session;
  rrf::gui::MainWindow window(session, cli.value(resources));
  window.resize(1500, 950);
  window.show();

  if (cli.isSet(shot)) {
    const QString file = cli.value(shot);
    (void)session.engine().arm();
    auto* starter = new QTimer(&window);
    QObject::connect(starter, &QTimer::timeout, &window, [&session, starter] {
      if (session.engine().status().state == rrf::EngineState::Armed) {
        (void)session.engine().start();
        starter->stop();
      }
    });
    starter->start(10);
    auto threadCpuS = [] {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const double cpu0_s = threadCpuS();
    const std::uint64_t frames0 = window.framesDrawn();
    QTimer::singleShot(
        static_cast<int>(quit_after_s * 1000.0), &window, [&window, file, threadCpuS, cpu0_s, frames0, quit_after_s] {
          const double cpu_s = threadCpuS() - cpu0_s;
          const auto frames = window.framesDrawn() - frames0;
          std::cout << "rrf-workbench: " << frames << " frames in " << quit_after_s << " s ("
                    << static_cast<double>(frames) / quit_after_s << " per second), GUI thread CPU "
                    << 100.0 * cpu_s / quit_after_s << " % of one core\n";
          window.frame();
          const bool saved = window.saveScreenshot(file);
          if (!saved) std::cerr << "rrf-workbench: could not write the screenshot to '" << file.toStdString() << "'\n";
          QApplication::exit(saved ? 0 : 1);
        });
  }
  return QApplication::exec();
}
