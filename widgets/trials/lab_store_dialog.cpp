#include "trials/lab_store_dialog.hpp"

#include <QCloseEvent>
#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QDialogButtonBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QThread>
#include <QVBoxLayout>
#include <exception>

#include "trials/lab_store_window.hpp"

namespace rrf::gui {

QString lastLabStoreLocation() { return QSettings().value(QLatin1String(kLabStoreLocationKey)).toString(); }

void rememberLabStoreLocation(const QString& location) {
  QSettings().setValue(QLatin1String(kLabStoreLocationKey), location.trimmed());
}

std::optional<QString> labStoreLocationProblem(const QString& location) {
  const QString l = location.trimmed();
  if (l.isEmpty())
    return QCoreApplication::translate("LabStoreDialog",
                                       "Give the lab store's location: a service name (service=rrf-lab) or a "
                                       "postgresql:// URI.");
  if (!Workspace::isLabStoreLocation(l))
    return QCoreApplication::translate("LabStoreDialog",
                                       "'%1' is not a lab store location: give a postgresql:// URI or a libpq "
                                       "connection string such as service=rrf-lab.")
        .arg(l);
  return std::nullopt;
}

LabStoreDialog::LabStoreDialog(QWidget* parent) : QDialog(parent) {
  qRegisterMetaType<rrf::gui::LabStoreWindow*>();  // connected()'s argument, for queued connections and spies
  setObjectName(QStringLiteral("lab-store-dialog"));
  setWindowTitle(tr("Connect to lab store"));
  setModal(false);
  auto* layout = new QVBoxLayout(this);
  // Never smaller than what it holds: the message below comes and goes, and the E-STOP strip is added
  // above the contents when the dialog is first shown.
  layout->setSizeConstraint(QLayout::SetMinimumSize);
  layout->addWidget(new QLabel(tr("Lab store location"), this));
  location_ = new QLineEdit(this);
  location_->setObjectName(QStringLiteral("lab-store-location"));
  location_->setPlaceholderText(tr("service=rrf-lab  or  postgresql://db.lab/rrf"));
  location_->setText(lastLabStoreLocation());
  location_->setMinimumWidth(location_->fontMetrics().horizontalAdvance(QLatin1Char('x')) * 56);
  layout->addWidget(location_);
  auto* note = new QLabel(tr("The password is never typed here: it goes in ~/.pgpass or in a service file "
                             "(~/.pg_service.conf). A location that holds a password is refused."),
                          this);
  note->setObjectName(QStringLiteral("lab-store-note"));
  note->setWordWrap(true);
  layout->addWidget(note);
  message_ = new QLabel(this);
  message_->setObjectName(QStringLiteral("lab-store-message"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  message_->hide();
  layout->addWidget(message_);
  auto* buttons = new QDialogButtonBox(this);
  connect_ = buttons->addButton(tr("Connect"), QDialogButtonBox::AcceptRole);
  connect_->setObjectName(QStringLiteral("lab-store-connect"));
  connect_->setDefault(true);
  QPushButton* close = buttons->addButton(QDialogButtonBox::Close);
  connect(connect_, &QPushButton::clicked, this, [this] { (void)startConnect(); });
  connect(close, &QPushButton::clicked, this, &QDialog::close);
  layout->addWidget(buttons);
}

LabStoreDialog::~LabStoreDialog() = default;

QString LabStoreDialog::location() const { return location_->text().trimmed(); }

void LabStoreDialog::setLocation(const QString& location) { location_->setText(location); }

void LabStoreDialog::showMessage(const QString& text, bool error) {
  message_->setText(text);
  message_->setStyleSheet(error ? QStringLiteral("color: #b71c1c;") : QString());
  message_->setVisible(!text.isEmpty());
  if (isVisible()) adjustSize();  // room for the message's lines
}

std::optional<QString> LabStoreDialog::startConnect() {
  if (connecting()) return tr("Already connecting.");
  const QString loc = location();
  if (auto problem = labStoreLocationProblem(loc)) {
    showMessage(*problem, true);
    return problem;
  }
  connect_->setEnabled(false);
  location_->setEnabled(false);
  showMessage(tr("Connecting to %1...").arg(loc), false);
  // The attempt owns its result, not the dialog: closing the dialog abandons it (an unreachable server
  // can take minutes to time out without connect_timeout), and the thread ends on its own.
  struct Result {
    std::shared_ptr<TrialStore> store;
    QString error;
  };
  auto result = std::make_shared<Result>();
  const int attempt = ++attempt_;
  pending_ = attempt;
  QThread* thread = QThread::create([result, loc] {
    try {
      result->store = std::make_shared<TrialStore>(TrialStore::open(loc.toStdString()));
    } catch (const TrialStoreError& e) {
      result->error = QString::fromStdString(e.what());
    } catch (const std::exception& e) {
      result->error = QCoreApplication::translate("LabStoreDialog", "cannot open the lab store: %1")
                          .arg(QString::fromStdString(e.what()));
    }
  });
  thread->setObjectName(QStringLiteral("rrf-lab-connect"));
  connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  // Queued to this dialog's thread; dropped when the dialog is gone.
  connect(thread, &QThread::finished, this, [this, result, loc, attempt] {
    if (attempt != pending_) return;  // abandoned
    done(std::move(result->store), loc, result->error);
  });
  thread->start();
  return std::nullopt;
}

bool LabStoreDialog::waitForConnect(int timeout_ms) {
  QDeadlineTimer deadline(timeout_ms);
  while (connecting() && !deadline.hasExpired()) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(5);
  }
  return !connecting();
}

void LabStoreDialog::done(std::shared_ptr<TrialStore> store, const QString& location, const QString& error) {
  pending_ = 0;
  connect_->setEnabled(true);
  location_->setEnabled(true);
  if (!store) {
    showMessage(tr("Not connected: %1").arg(error), true);
    Q_EMIT failed(error);
    return;
  }
  rememberLabStoreLocation(location);
  showMessage({}, false);
  auto* window = new LabStoreWindow(parentWidget());
  window->setStore(std::move(store), location);
  window->show();
  window->raise();
  Q_EMIT connected(window);
  close();
}

void LabStoreDialog::closeEvent(QCloseEvent* e) {
  if (connecting()) {  // abandon the attempt in hand: its store is closed when it ends
    pending_ = 0;
    connect_->setEnabled(true);
    location_->setEnabled(true);
    showMessage({}, false);
  }
  QDialog::closeEvent(e);
}

}  // namespace rrf::gui
