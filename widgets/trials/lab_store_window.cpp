#include "trials/lab_store_window.hpp"

#include <QGuiApplication>
#include <QLabel>
#include <QScreen>
#include <QVBoxLayout>

#include "trials/trials_view.hpp"

namespace rrf::gui {

LabStoreWindow::LabStoreWindow(QWidget* parent) : QWidget(parent, Qt::Window) {
  setObjectName(QStringLiteral("lab-store-window"));
  setAttribute(Qt::WA_DeleteOnClose);
  auto* layout = new QVBoxLayout(this);
  header_ = new QLabel(this);
  header_->setObjectName(QStringLiteral("lab-store-header"));
  header_->setWordWrap(true);
  header_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(header_);
  view_ = new TrialsView(workspace_, this);
  layout->addWidget(view_, 1);
  setWindowTitle(tr("Lab store"));
  // As much of the screen as the main window would take, never more than it has.
  const QScreen* screen = parent ? parent->screen() : QGuiApplication::primaryScreen();
  const QRect avail = screen ? screen->availableGeometry() : QRect(0, 0, 1366, 768);
  resize(std::min(1500, avail.width() - 40), std::min(900, avail.height() - 60));
}

LabStoreWindow::~LabStoreWindow() = default;

void LabStoreWindow::setStore(std::shared_ptr<TrialStore> store, const QString& location) {
  workspace_.adopt(std::move(store), location);
  const QString name = workspace_.describe();
  setWindowTitle(tr("Lab store - %1").arg(name));
  header_->setText(tr("Every rig's trials in %1. Nothing is recorded here: each rig records into its own "
                      "workspace and pushes its finished trials (File > Sync to lab store...).")
                       .arg(name));
}

}  // namespace rrf::gui
