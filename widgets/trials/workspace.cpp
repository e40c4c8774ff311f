#include "trials/workspace.hpp"

#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>

namespace rrf::gui {

Workspace::Workspace(QObject* parent) : QObject(parent) {}

Workspace::~Workspace() = default;

QString Workspace::defaultPath() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
      .filePath(QStringLiteral("workspace.rrfw"));
}

bool Workspace::isLabStoreLocation(const QString& location) {
  return TrialStore::isLabStoreLocation(location.trimmed().toStdString());
}

bool Workspace::isLabStore() const { return store_ && store_->isLabStore(); }

QString Workspace::describe() const { return store_ ? QString::fromStdString(store_->describe()) : QString(); }

std::optional<QString> Workspace::open(const QString& path, const TrialStoreOptions& options) {
  if (isLabStoreLocation(path)) {
    // A lab store: nothing on this disk to create; the location stays as given (it holds no password:
    // the store refuses one that does).
    const QString location = path.trimmed();
    try {
      auto store = std::make_shared<TrialStore>(TrialStore::open(location.toStdString(), options));
      store_ = std::move(store);
      path_ = location;
    } catch (const TrialStoreError& e) {
      return QString::fromStdString(e.what());
    } catch (const std::exception& e) {
      return tr("cannot open the lab store: %1").arg(QString::fromStdString(e.what()));
    }
    Q_EMIT opened(path_);
    Q_EMIT trialsChanged();
    return std::nullopt;
  }
  const QFileInfo info(path);
  // The default location may not exist yet on a fresh machine; the store does not create folders.
  if (!info.exists() && !QDir().mkpath(info.absolutePath()))
    return tr("cannot create the folder '%1' for the workspace").arg(info.absolutePath());
  try {
    auto store = std::make_shared<TrialStore>(TrialStore::open(info.absoluteFilePath().toStdString(), options));
    store_ = std::move(store);
    path_ = info.absoluteFilePath();
  } catch (const TrialStoreError& e) {
    return QString::fromStdString(e.what());
  } catch (const std::exception& e) {
    return tr("cannot open the workspace '%1': %2").arg(path, QString::fromStdString(e.what()));
  }
  Q_EMIT opened(path_);
  Q_EMIT trialsChanged();
  return std::nullopt;
}

void Workspace::adopt(std::shared_ptr<TrialStore> store, const QString& path) {
  if (!store) return close();
  store_ = std::move(store);
  path_ = path;
  Q_EMIT opened(path_);
  Q_EMIT trialsChanged();
}

void Workspace::close() {
  if (!store_) return;
  store_.reset();
  path_.clear();
  Q_EMIT closed();
  Q_EMIT trialsChanged();
}

}  // namespace rrf::gui
