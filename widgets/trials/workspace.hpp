#pragma once
// The workbench's workspace: one trial store file that the recorder writes and the Trials view reads.
// Opening a file that is not a workspace (another SQLite database, a damaged or newer file) keeps the
// workspace open before, leaves the file untouched (TrialStore refuses it before writing) and returns
// the store's message.
//
// A Workspace may also hold a PostgreSQL lab store (TrialStore::isLabStoreLocation: a postgresql:// URI
// or a libpq connection string): the lab store window browses one. The main window's workspace, which
// the recorder writes, is always a file: a rig records locally and pushes finished trials (lab_sync).
//
// GUI thread: open() and the signals. The store itself may be used from any thread (the recorder's).
#include <QObject>
#include <QString>
#include <memory>
#include <optional>

#include "trial/store/trial_store.hpp"

namespace rrf::gui {

class Workspace : public QObject {
  Q_OBJECT
 public:
  explicit Workspace(QObject* parent = nullptr);
  ~Workspace() override;

  // <AppDataLocation>/workspace.rrfw: where the workbench keeps its trials unless told otherwise.
  static QString defaultPath();

  // Opens (or creates) the file, or connects to the lab store at that location (no folder is made
  // for one). On failure returns the message and keeps the previous workspace.
  std::optional<QString> open(const QString& path, const TrialStoreOptions& options = {});
  // Takes a store opened elsewhere (a lab store connected to off the GUI thread) as this workspace.
  void adopt(std::shared_ptr<TrialStore> store, const QString& path);
  void close();
  bool isOpen() const noexcept { return static_cast<bool>(store_); }
  // The file's absolute path, or the lab store's location as given.
  QString path() const { return path_; }
  // Whether the open store is a lab store; false when none is open.
  bool isLabStore() const;
  // How the store names itself ("trial store /path/ws.rrfw", "lab store db.lab:5432/rrf"); empty when
  // none is open.
  QString describe() const;
  static bool isLabStoreLocation(const QString& location);
  // Shared with the recorder, which may still hold it after the workspace changed.
  std::shared_ptr<TrialStore> store() const { return store_; }

  // The trials changed (recorded, edited): views re-read the list.
  void notifyTrialsChanged() { Q_EMIT trialsChanged(); }

 Q_SIGNALS:
  void opened(const QString& path);
  void closed();
  void trialsChanged();

 private:
  std::shared_ptr<TrialStore> store_;
  QString path_;
};

}  // namespace rrf::gui
