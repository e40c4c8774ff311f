// The workbench and the lab store: the trials table's Rig and Synced columns, the sync dialog against a
// server that cannot be reached (a clear message, Start again), Cancel while it retries, the connect
// dialog refusing a location with a password, and - with RRF_TEST_LAB_STORE naming a superuser of a
// throwaway cluster (scripts/pg-test-cluster.sh) - a real sync into a fresh lab store and the window
// that browses it.
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <QApplication>
#include <QDir>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTableView>
#include <QTemporaryDir>
#include <QTest>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "trial/store/lab_admin.hpp"
#include "trial/store/lab_sync.hpp"
#include "trial/store/store_test_support.hpp"
#include "trial/store/trial_store.hpp"
#include "trials/lab_store_dialog.hpp"
#include "trials/lab_store_window.hpp"
#include "trials/lab_sync_dialog.hpp"
#include "trials/trial_list_model.hpp"
#include "trials/trials_view.hpp"
#include "trials/workspace.hpp"

namespace rrf::gui {
namespace {

// A port nothing listens on: the connection is refused at once, and connect_timeout bounds the rest.
const QString kUnreachable = QStringLiteral("host=127.0.0.1 port=1 connect_timeout=1 dbname=x");

TrialMeta rigMeta(const std::string& rig_name, const std::string& footwear) {
  TrialMeta m;
  m.controller = "pid";
  m.mode = "position";
  m.rate_hz = 1000.0;
  m.profile_name = "synthetic";
  m.operator_name = "Ana";
  m.footwear_id = footwear;
  m.config_json = "{}";
  m.rig_id = "rig-00000000000000000000000000000042";  // fixed, so the PC's own identity is not used
  m.rig_name = rig_name;
  return m;
}

// A workspace file with `n` finished trials recorded on "bench-2" (the last one with no rig name).
struct WorkspaceFile {
  explicit WorkspaceFile(int n) : path(dir.filePath(QStringLiteral("rig.rrfw"))) {
    TrialStore store = TrialStore::open(path.toStdString());
    const auto samples = rrf::test::rampSamples(1500);
    for (int i = 0; i < n; ++i) {
      const TrialId id = store.beginTrial(rigMeta(i + 1 < n ? "bench-2" : "", "shoe-" + std::to_string(i)));
      store.appendSamples(id, samples.data(), samples.size());
      store.finishTrial(id);
      ids.push_back(id);
    }
  }
  QTemporaryDir dir;
  QString path;
  std::vector<TrialId> ids;
};

QString cell(const TrialListModel* m, TrialId id, int column, int role = Qt::DisplayRole) {
  return m->data(m->index(m->rowOf(id), column), role).toString();
}

TEST(LabStoreUi, RigAndSyncedColumns) {
  WorkspaceFile ws(3);
  {
    TrialStore store = TrialStore::open(ws.path.toStdString());
    store.recordSync(ws.ids[1], SyncMark{"ls-0123", "lab store db.lab:5432/rrf", 7, std::string(64, 'a'),
                                         "2025-01-31T14:05:09.123Z", std::string(64, 'b'), std::string(64, 'c')});
  }
  Workspace workspace;
  ASSERT_FALSE(workspace.open(ws.path).has_value());
  EXPECT_FALSE(workspace.isLabStore());
  TrialsView view(workspace);
  const TrialListModel* m = view.listModel();
  ASSERT_EQ(m->rowCount(), 3);
  EXPECT_EQ(m->headerData(TrialListModel::Rig, Qt::Horizontal).toString(), QStringLiteral("Rig"));
  EXPECT_EQ(m->headerData(TrialListModel::Synced, Qt::Horizontal).toString(), QStringLiteral("Synced"));
  EXPECT_EQ(cell(m, ws.ids[0], TrialListModel::Rig), QStringLiteral("bench-2"));
  EXPECT_EQ(cell(m, ws.ids[2], TrialListModel::Rig), QStringLiteral("-"));
  EXPECT_EQ(cell(m, ws.ids[0], TrialListModel::Synced), QString());
  EXPECT_EQ(cell(m, ws.ids[0], TrialListModel::Synced, Qt::ToolTipRole), QString());
  EXPECT_EQ(cell(m, ws.ids[1], TrialListModel::Synced), QString(QChar(0x2713)));
  EXPECT_EQ(cell(m, ws.ids[1], TrialListModel::Synced, Qt::ToolTipRole),
            QStringLiteral("Synced to lab store db.lab:5432/rrf"));
  // The columns before them are where they were.
  EXPECT_EQ(cell(m, ws.ids[1], TrialListModel::Footwear), QStringLiteral("shoe-1"));
  EXPECT_EQ(cell(m, ws.ids[1], TrialListModel::Status), QStringLiteral("complete"));
  EXPECT_EQ(cell(m, ws.ids[1], TrialListModel::Duration), QStringLiteral("1.500 s"));
  // A workspace file offers Sync... when the window asks for it; the table says whose trials they are.
  EXPECT_FALSE(view.syncButton()->isVisibleTo(&view));
  view.setSyncOffered(true);
  EXPECT_TRUE(view.syncButton()->isVisibleTo(&view));
  QSignalSpy asked(&view, &TrialsView::syncRequested);
  QTest::mouseClick(view.syncButton(), Qt::LeftButton);
  EXPECT_EQ(asked.count(), 1);
}

TEST(LabStoreUi, WorkspaceOpensALabStoreLocationWithoutMakingAFolder) {
  Workspace workspace;
  const QString before = QDir::currentPath();
  const auto err = workspace.open(kUnreachable);
  ASSERT_TRUE(err.has_value());
  EXPECT_FALSE(err->contains(QStringLiteral("folder"))) << err->toStdString();
  EXPECT_FALSE(workspace.isOpen());
  EXPECT_FALSE(QDir(before).exists(kUnreachable));
  EXPECT_TRUE(Workspace::isLabStoreLocation(QStringLiteral("postgresql://db.lab/rrf")));
  EXPECT_TRUE(Workspace::isLabStoreLocation(QStringLiteral("service=rrf-lab")));
  EXPECT_FALSE(Workspace::isLabStoreLocation(QStringLiteral("/tmp/rig.rrfw")));
}

TEST(LabStoreUi, SyncToAnUnreachableStoreSaysSoAndStartsAgain) {
  WorkspaceFile ws(2);
  Workspace workspace;
  ASSERT_FALSE(workspace.open(ws.path).has_value());
  LabSyncDialog dialog(workspace);
  dialog.show();
  dialog.setLocation(kUnreachable);
  dialog.options().retry_for = std::chrono::milliseconds(1500);
  dialog.options().retry_every = std::chrono::milliseconds(200);
  QSignalSpy changed(&workspace, &Workspace::trialsChanged);
  ASSERT_FALSE(dialog.startSync().has_value());
  EXPECT_FALSE(dialog.startButton()->isEnabled());
  EXPECT_TRUE(dialog.cancelButton()->isEnabled());
  ASSERT_TRUE(dialog.waitForEnd(60000));
  EXPECT_FALSE(dialog.lastReport().has_value());
  const QString shown = dialog.currentLabel()->text();
  EXPECT_TRUE(shown.contains(QStringLiteral("cannot be reached"))) << shown.toStdString();
  EXPECT_TRUE(dialog.reportText()->toPlainText().contains(QStringLiteral("cannot be reached")));
  EXPECT_TRUE(dialog.startButton()->isEnabled());
  EXPECT_FALSE(dialog.cancelButton()->isEnabled());
  EXPECT_TRUE(dialog.locationEdit()->isEnabled());
  EXPECT_GE(changed.count(), 1);
  // Nothing was marked.
  for (const auto& t : workspace.store()->listTrials()) EXPECT_TRUE(t.synced_to.empty());
  // An unreachable store is not remembered as the lab store's location.
  EXPECT_NE(QSettings().value(QLatin1String(kLabStoreLocationKey)).toString(), kUnreachable);
}

TEST(LabStoreUi, CancelStopsASyncThatIsRetryingAndClosingWaitsForIt) {
  WorkspaceFile ws(1);
  Workspace workspace;
  ASSERT_FALSE(workspace.open(ws.path).has_value());
  LabSyncDialog dialog(workspace);
  dialog.show();
  dialog.setLocation(kUnreachable);
  dialog.options().retry_for = std::chrono::seconds(120);
  dialog.options().retry_every = std::chrono::milliseconds(100);
  ASSERT_FALSE(dialog.startSync().has_value());
  // The progress callback's retry line reaches the dialog.
  for (int i = 0; i < 600 && !dialog.currentLabel()->text().contains(QStringLiteral("retrying")); ++i) QTest::qWait(20);
  ASSERT_TRUE(dialog.currentLabel()->text().contains(QStringLiteral("retrying")))
      << dialog.currentLabel()->text().toStdString();
  const auto t0 = std::chrono::steady_clock::now();
  dialog.reject();  // Close while it runs: cancels, and closes once the sync has stopped
  EXPECT_TRUE(dialog.job()->cancelRequested());
  EXPECT_TRUE(dialog.isVisible());
  ASSERT_TRUE(dialog.waitForEnd(30000));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
  ASSERT_TRUE(dialog.lastReport().has_value());
  EXPECT_TRUE(dialog.lastReport()->stopped);
  EXPECT_FALSE(dialog.isVisible());
  EXPECT_TRUE(dialog.startButton()->isEnabled());
}

TEST(LabStoreUi, SyncRefusesWhatIsNotALabStoreLocation) {
  WorkspaceFile ws(1);
  Workspace workspace;
  ASSERT_FALSE(workspace.open(ws.path).has_value());
  LabSyncDialog dialog(workspace);
  dialog.setLocation(QStringLiteral("/tmp/elsewhere.rrfw"));
  const auto why = dialog.startSync();
  ASSERT_TRUE(why.has_value());
  EXPECT_TRUE(why->contains(QStringLiteral("not a lab store location"))) << why->toStdString();
  EXPECT_FALSE(dialog.running());
  EXPECT_TRUE(dialog.startButton()->isEnabled());
}

TEST(LabStoreUi, ConnectRefusesALocationWithAPassword) {
  QSettings().remove(QLatin1String(kLabStoreLocationKey));
  LabStoreDialog dialog;
  dialog.show();
  EXPECT_EQ(dialog.locationEdit()->placeholderText(), QStringLiteral("service=rrf-lab  or  postgresql://db.lab/rrf"));
  QSignalSpy connected(&dialog, &LabStoreDialog::connected);
  QSignalSpy failed(&dialog, &LabStoreDialog::failed);
  for (const QString& location : {QStringLiteral("host=127.0.0.1 port=1 dbname=x password=secret"),
                                  QStringLiteral("postgresql://ana:secret@127.0.0.1:1/x")}) {
    dialog.setLocation(location);
    ASSERT_FALSE(dialog.startConnect().has_value());
    ASSERT_TRUE(dialog.waitForConnect(30000));
    const QString shown = dialog.messageLabel()->text();
    EXPECT_TRUE(dialog.messageLabel()->isVisibleTo(&dialog));
    EXPECT_TRUE(shown.contains(QStringLiteral("password"), Qt::CaseInsensitive)) << shown.toStdString();
    EXPECT_FALSE(shown.contains(QStringLiteral("secret"))) << shown.toStdString();
    EXPECT_TRUE(dialog.connectButton()->isEnabled());
  }
  EXPECT_EQ(connected.count(), 0);
  EXPECT_EQ(failed.count(), 2);
  EXPECT_TRUE(QSettings().value(QLatin1String(kLabStoreLocationKey)).toString().isEmpty());
}

// --- a real lab store (RRF_TEST_LAB_STORE)

std::string envOr(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// conninfo (key=value or URI) with its dbname replaced, as key=value.
std::string withDbname(const std::string& conninfo, const std::string& dbname) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(conninfo.c_str(), &err);
  if (opts == nullptr) {
    const std::string what = err ? err : "cannot parse";
    PQfreemem(err);
    throw std::runtime_error("RRF_TEST_LAB_STORE: " + what);
  }
  std::string out;
  const auto add = [&out](const std::string& k, const std::string& v) {
    std::string q;
    for (char c : v) {
      if (c == '\'' || c == '\\') q += '\\';
      q += c;
    }
    out += (out.empty() ? "" : " ") + k + "='" + q + "'";
  };
  for (PQconninfoOption* o = opts; o->keyword != nullptr; ++o)
    if (o->val != nullptr && std::string(o->keyword) != "dbname") add(o->keyword, o->val);
  PQconninfoFree(opts);
  add("dbname", dbname);
  return out;
}

// CREATE DATABASE rrf_w_<pid> on the cluster; DROP ... WITH (FORCE) at the end.
class ScratchDatabase {
 public:
  explicit ScratchDatabase(std::string admin) : admin_(std::move(admin)), name_("rrf_w_" + std::to_string(getpid())) {
    exec("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
    exec("CREATE DATABASE " + name_);
  }
  ~ScratchDatabase() {
    try {
      exec("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  std::string conninfo() const { return withDbname(admin_, name_); }

 private:
  void exec(const std::string& sql) {
    PGconn* c = PQconnectdb(admin_.c_str());
    const bool ok = PQstatus(c) == CONNECTION_OK;
    if (ok)
      PQsetNoticeProcessor(
          c, [](void*, const char*) {}, nullptr);  // "does not exist, skipping"
    std::string what = ok ? std::string() : PQerrorMessage(c);
    if (ok) {
      PGresult* r = PQexec(c, sql.c_str());
      if (PQresultStatus(r) != PGRES_COMMAND_OK) what = sql + ": " + PQresultErrorMessage(r);
      PQclear(r);
    }
    PQfinish(c);
    if (!what.empty()) throw std::runtime_error(what);
  }
  std::string admin_;
  std::string name_;
};

TEST(LabStoreUi, SyncIntoARealLabStoreMarksTheTrialsAndItsWindowListsThem) {
  const std::string admin = envOr("RRF_TEST_LAB_STORE");
  if (admin.empty()) {
    if (envOr("RRF_TEST_LAB_STORE_REQUIRED") == "1")
      FAIL() << "RRF_TEST_LAB_STORE is not set (start a cluster: eval \"$(bash scripts/pg-test-cluster.sh start "
                "/tmp/rrf-pg)\")";
    GTEST_SKIP() << "RRF_TEST_LAB_STORE is not set: no PostgreSQL server to sync to";
  }
  ScratchDatabase db(admin);
  const std::string lab = db.conninfo();
  initLabStore(lab);

  WorkspaceFile ws(3);
  Workspace workspace;
  ASSERT_FALSE(workspace.open(ws.path).has_value());
  TrialsView view(workspace);
  LabSyncDialog dialog(workspace);
  dialog.show();
  dialog.setLocation(QString::fromStdString(lab));
  dialog.options().retry_for = std::chrono::seconds(10);
  ASSERT_FALSE(dialog.startSync().has_value());
  ASSERT_TRUE(dialog.waitForEnd(120000));
  ASSERT_TRUE(dialog.lastReport().has_value()) << dialog.lastError().toStdString();
  const LabSyncReport& report = *dialog.lastReport();
  EXPECT_TRUE(report.ok()) << report.summary();
  EXPECT_EQ(report.pushed, 3u);
  EXPECT_EQ(dialog.progressBar()->value(), 3);
  EXPECT_EQ(dialog.progressBar()->maximum(), 3);
  EXPECT_TRUE(dialog.reportText()->toPlainText().contains(QStringLiteral("3 pushed")))
      << dialog.reportText()->toPlainText().toStdString();
  EXPECT_EQ(QSettings().value(QLatin1String(kLabStoreLocationKey)).toString(), QString::fromStdString(lab));

  // The view re-read the list at the end: every trial carries its mark.
  const TrialListModel* m = view.listModel();
  ASSERT_EQ(m->rowCount(), 3);
  for (TrialId id : ws.ids) {
    EXPECT_EQ(cell(m, id, TrialListModel::Synced), QString(QChar(0x2713)));
    EXPECT_EQ(cell(m, id, TrialListModel::Synced, Qt::ToolTipRole),
              QStringLiteral("Synced to %1").arg(QString::fromStdString(report.store_name)));
  }

  // A second sync pushes nothing again.
  ASSERT_FALSE(dialog.startSync().has_value());
  ASSERT_TRUE(dialog.waitForEnd(120000));
  ASSERT_TRUE(dialog.lastReport().has_value()) << dialog.lastError().toStdString();
  EXPECT_EQ(dialog.lastReport()->pushed, 0u);
  EXPECT_EQ(dialog.lastReport()->already, 3u);

  // Connect to lab store: a window of its own lists the three trials with their rig.
  LabStoreDialog connect_dialog;
  connect_dialog.show();
  EXPECT_EQ(connect_dialog.location(), QString::fromStdString(lab));  // remembered
  QSignalSpy connected(&connect_dialog, &LabStoreDialog::connected);
  ASSERT_FALSE(connect_dialog.startConnect().has_value());
  ASSERT_TRUE(connect_dialog.waitForConnect(60000));
  ASSERT_EQ(connected.count(), 1) << connect_dialog.messageLabel()->text().toStdString();
  std::unique_ptr<LabStoreWindow> window(connected.front().front().value<LabStoreWindow*>());
  ASSERT_NE(window, nullptr);
  window->setAttribute(Qt::WA_DeleteOnClose, false);  // the test owns it
  EXPECT_TRUE(window->workspace().isLabStore());
  EXPECT_EQ(window->windowTitle(), QStringLiteral("Lab store - %1").arg(window->workspace().describe()));
  EXPECT_FALSE(window->trialsView()->syncButton()->isVisibleTo(window.get()));
  EXPECT_TRUE(window->trialsView()->trialTable()->isColumnHidden(TrialListModel::Synced));
  const TrialListModel* lm = window->trialsView()->listModel();
  ASSERT_EQ(lm->rowCount(), 3);
  int bench = 0;
  for (int r = 0; r < 3; ++r)
    if (lm->data(lm->index(r, TrialListModel::Rig)).toString() == QStringLiteral("bench-2")) ++bench;
  EXPECT_EQ(bench, 2);
  window.reset();
  QApplication::processEvents();
}

}  // namespace
}  // namespace rrf::gui
