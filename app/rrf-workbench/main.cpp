// rrf-workbench: the operator workbench against the digital twin (the default rig).
//   rrf-workbench [--resources DIR] [--workspace FILE] [--show live|trials] [--select all|ID,ID,...]
//                 [--screenshot FILE.png --quit-after SECONDS]
// --workspace: the trial workspace to record into and browse (default <AppDataLocation>/workspace.rrfw).
// --show trials opens the Trials view; --select selects those trials in it (the comparison follows).
// With --screenshot it arms and starts a twin trial itself, grabs the window after --quit-after
// seconds (default 3) and exits: the docs' screenshots come from it. It then also prints the frame rate
// and the GUI thread's CPU time over the run (the target: under 30 % of one core).
// With --screenshot and --show trials it runs no trial: it selects --select in the Trials view, grabs
// the window after --quit-after seconds and prints how long the selection took to compare and paint.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QMessageBox>
#include <QSize>
#include <QTimer>
#include <ctime>
#include <iostream>
#include <vector>

#include "common/resource_paths.hpp"
#include "common/version.hpp"
#include "panels/control_panel.hpp"
#include "trials/trial_list_model.hpp"
#include "trials/trials_view.hpp"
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
                               QStringLiteral("DIR"), QString::fromStdString(rrf::resourcesDir().string()));
  QCommandLineOption rig_opt(
      QStringLiteral("rig"),
      QStringLiteral("The rig: virtual (default: the digital twin as two simulated CiA 402 drives on "
                     "an in-process virtual CAN bus), twin (in-process, no CAN) or socketcan."),
      QStringLiteral("KIND"), QStringLiteral("virtual"));
  QCommandLineOption iface_opt(QStringLiteral("iface"), QStringLiteral("SocketCAN interface for --rig socketcan."),
                               QStringLiteral("NAME"), QStringLiteral("can0"));
  QCommandLineOption can_log_opt(QStringLiteral("can-log"),
                                 QStringLiteral("Record the CAN traffic in candump -L format (CAN rigs)."),
                                 QStringLiteral("FILE"));
  QCommandLineOption drive_config_opt(
      QStringLiteral("drive-config"),
      QStringLiteral("The per-drive configuration (JSON: node ids, PDO numbers, extra SDO writes, EDS files; "
                     "CAN rigs; docs/rig-setup.md)."),
      QStringLiteral("FILE"));
  QCommandLineOption shot(QStringLiteral("screenshot"),
                          QStringLiteral("Run a twin trial, save the window as PNG, exit."), QStringLiteral("FILE"));
  QCommandLineOption after(QStringLiteral("quit-after"), QStringLiteral("Seconds before the screenshot (default 3)."),
                           QStringLiteral("SECONDS"), QStringLiteral("3"));
  QCommandLineOption workspace(QStringLiteral("workspace"), QStringLiteral("The trial workspace file."),
                               QStringLiteral("FILE"));
  QCommandLineOption show(QStringLiteral("show"), QStringLiteral("The view to show: live (default) or trials."),
                          QStringLiteral("VIEW"), QStringLiteral("live"));
  QCommandLineOption select(QStringLiteral("select"),
                            QStringLiteral("Trials to select in the Trials view: all, or ids like 1,2,5."),
                            QStringLiteral("IDS"));
  QCommandLineOption size_opt(QStringLiteral("size"),
                              QStringLiteral("The window's size, e.g. 1366x768 (screenshots; default: the saved "
                                             "size, or the screen's free area on a first start)."),
                              QStringLiteral("WxH"));
  QCommandLineOption length_opt(QStringLiteral("trial-length"),
                                QStringLiteral("The trials' planned length in seconds (Operate > Length; 0: until "
                                               "stopped): a trial that reaches it stops and is recorded completed."),
                                QStringLiteral("SECONDS"));
  cli.addOptions({resources, workspace, show, select, shot, after, rig_opt, iface_opt, can_log_opt, drive_config_opt,
                  size_opt, length_opt});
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

  const QString view = cli.value(show);
  if (view != QStringLiteral("live") && view != QStringLiteral("trials")) {
    std::cerr << "rrf-workbench: --show: expected live or trials, got '" << view.toStdString() << "'\n";
    return 2;
  }
  std::vector<rrf::TrialId> ids;
  const bool select_all = cli.value(select) == QStringLiteral("all");
  if (cli.isSet(select) && !select_all) {
    for (const QString& part : cli.value(select).split(QLatin1Char(','), Qt::SkipEmptyParts)) {
      const qlonglong id = part.trimmed().toLongLong(&ok);
      if (!ok || id <= 0) {
        std::cerr << "rrf-workbench: --select: expected all or trial ids like 1,2,5, got '"
                  << cli.value(select).toStdString() << "'\n";
        return 2;
      }
      ids.push_back(rrf::TrialId{id});
    }
  }

  double trial_length_s = -1.0;
  if (cli.isSet(length_opt)) {
    trial_length_s = cli.value(length_opt).toDouble(&ok);
    if (!ok || trial_length_s < 0.0 || trial_length_s > 86400.0) {
      std::cerr << "rrf-workbench: --trial-length: expected seconds between 0 and 86400, got '"
                << cli.value(length_opt).toStdString() << "'\n";
      return 2;
    }
  }
  QSize window_size;
  if (cli.isSet(size_opt)) {
    const QStringList wh = cli.value(size_opt).split(QLatin1Char('x'));
    bool w_ok = false, h_ok = false;
    if (wh.size() == 2) window_size = QSize(wh[0].toInt(&w_ok), wh[1].toInt(&h_ok));
    if (!w_ok || !h_ok || window_size.width() < 640 || window_size.height() < 480 || window_size.width() > 7680 ||
        window_size.height() > 4320) {
      std::cerr << "rrf-workbench: --size: expected WIDTHxHEIGHT between 640x480 and 7680x4320, got '"
                << cli.value(size_opt).toStdString() << "'\n";
      return 2;
    }
  }

  rrf::gui::SessionOptions session_options;
  const auto rig_kind = rrf::hw::parseRigKind(cli.value(rig_opt).toStdString());
  if (!rig_kind) {
    std::cerr << "rrf-workbench: --rig: expected virtual, twin or socketcan, got '" << cli.value(rig_opt).toStdString()
              << "'\n";
    return 2;
  }
  session_options.rig = *rig_kind;
  session_options.iface = cli.value(iface_opt).toStdString();
  session_options.can_log = cli.value(can_log_opt).toStdString();
  session_options.drive_config = cli.value(drive_config_opt).toStdString();
  std::unique_ptr<rrf::gui::WorkbenchSession> session_ptr;
  try {
    session_ptr = std::make_unique<rrf::gui::WorkbenchSession>(session_options);
  } catch (const rrf::hw::RigSetupError& e) {
    // A dead bus or a missing interface: say what is wrong, and run on the digital twin instead so the
    // operator can still work (the window's rig selector shows which rig it is).
    const QString msg = QStringLiteral(
                            "The rig could not be set up: %1\nThe workbench runs on the in-process digital "
                            "twin instead.")
                            .arg(QString::fromStdString(e.what()));
    std::cerr << "rrf-workbench: " << msg.toStdString() << "\n";
    session_options.rig = rrf::hw::RigKind::Twin;
    session_options.can_log.clear();
    session_options.drive_config.clear();
    session_ptr = std::make_unique<rrf::gui::WorkbenchSession>(session_options);
    if (!cli.isSet(shot)) QMessageBox::warning(nullptr, QStringLiteral("RRF Workbench: rig"), msg);
  }
  rrf::gui::WorkbenchSession& session = *session_ptr;
  rrf::gui::MainWindow window(session, cli.value(resources), cli.value(workspace));
  if (window_size.isValid()) window.resize(window_size);
  if (trial_length_s >= 0.0) window.controlPanel()->setLengthS(trial_length_s);
  window.show();  // at its saved size, or on a first start as large as the screen allows
  if (cli.isSet(workspace) && !window.lastWorkspaceMessage().isEmpty()) {
    std::cerr << "rrf-workbench: " << window.lastWorkspaceMessage().toStdString() << "\n";
    if (cli.isSet(shot)) return 1;
  }
  if (view == QStringLiteral("trials")) {
    window.showTrialsView(true);
    if (select_all)
      for (const auto& t : window.trialsView()->listModel()->trials()) ids.push_back(t.id);
    window.trialsView()->selectTrials(ids);
    if (cli.isSet(shot)) {
      const auto& t = window.trialsView()->lastTimings();
      std::cout << "rrf-workbench: first selection (trials read from the workspace): " << t.total_ms << " ms (load "
                << t.load_ms << ", compare " << t.compare_ms << ")\n";
    }
  }

  if (cli.isSet(shot) && view == QStringLiteral("trials")) {
    const QString file = cli.value(shot);
    QTimer::singleShot(static_cast<int>(quit_after_s * 1000.0), &window, [&window, &ids, file] {
      // Once more now the window has its final size, timed from the selection to the painted view.
      window.trialsView()->selectTrials(ids);
      const auto& t = window.trialsView()->lastTimings();
      std::cout << "rrf-workbench: " << window.trialsView()->selectedTrials().size()
                << " trials selected, compared and painted in " << t.total_ms << " ms (load " << t.load_ms
                << ", compare " << t.compare_ms << ", tables and plots " << t.fill_ms << ", paint " << t.paint_ms
                << ")\n";
      const bool saved = window.saveScreenshot(file);
      if (!saved) std::cerr << "rrf-workbench: could not write the screenshot to '" << file.toStdString() << "'\n";
      QApplication::exit(saved ? 0 : 1);
    });
  } else if (cli.isSet(shot)) {
    const QString file = cli.value(shot);
    auto* starter = new QTimer(&window);
    // A CAN rig brings its drives up first: the engine refuses to arm until they are, and to start
    // until they take torque; try each step again on the next tick until it is accepted.
    QObject::connect(starter, &QTimer::timeout, &window, [&session, starter] {
      const auto state = session.engine().status().state;
      if (state == rrf::EngineState::Idle) {
        (void)session.engine().arm();
      } else if (state == rrf::EngineState::Armed) {
        if (!session.engine().start()) starter->stop();
      } else {
        starter->stop();  // running, or it tripped: nothing more to start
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
