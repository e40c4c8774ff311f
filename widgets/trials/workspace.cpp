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

std::optional<QString> Workspace::open(const QString& path, const TrialStoreOptions& options) {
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

void Workspace::close() {
  if (!store_) return;
  store_.reset();
  path_.clear();
  Q_EMIT closed();
  Q_EMIT trialsChanged();
}

}  // namespace rrf::gui
