#include "trials/trials_view.hpp"

#include <QComboBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFrame>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSplitter>
#include <QTabWidget>
#include <QTableView>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <sstream>

#include "trial/trial_export.hpp"
#include "trial/trial_metadata.hpp"
#include "trials/comparison_table.hpp"
#include "trials/gait_cycle_plot.hpp"
#include "trials/hysteresis_view.hpp"
#include "trials/identification_results.hpp"
#include "trials/identify_dialog.hpp"
#include "trials/report_pdf.hpp"
#include "trials/rmse_bar_chart.hpp"
#include "trials/trial_filter_bar.hpp"
#include "trials/trial_info_panel.hpp"
#include "trials/trial_list_model.hpp"
#include "trials/trial_overlay_plot.hpp"

namespace rrf::gui {
namespace {

QByteArray bytesOf(const std::ostringstream& out) {
  const std::string s = out.str();
  return QByteArray(s.data(), static_cast<int>(s.size()));
}

QWidget* titled(const QString& title, QWidget* content, QWidget* controls, QWidget* parent) {
  auto* box = new QWidget(parent);
  auto* v = new QVBoxLayout(box);
  v->setContentsMargins(0, 0, 0, 0);
  auto* h = new QHBoxLayout;
  auto* label = new QLabel(QStringLiteral("<b>%1</b>").arg(title), box);
  h->addWidget(label);
  h->addStretch(1);
  if (controls) h->addWidget(controls);
  v->addLayout(h);
  v->addWidget(content, 1);
  return box;
}

QComboBox* jointBox(QWidget* parent) {
  auto* b = new QComboBox(parent);
  for (Joint j : kAllJoints) {
    const std::string_view n = jointName(j);
    b->addItem(QString::fromUtf8(n.data(), static_cast<int>(n.size())), static_cast<int>(jointIndex(j)));
  }
  return b;
}

}  // namespace

TrialsView::TrialsView(Workspace& workspace, QWidget* parent) : QWidget(parent), workspace_(workspace) {
  setObjectName(QStringLiteral("trials-view"));
  buildUi();
  connect(&workspace_, &Workspace::trialsChanged, this, &TrialsView::reload);
  connect(&workspace_, &Workspace::opened, this, [this] {
    cache_.clear();
    showStoreKind();
  });
  showStoreKind();
  reload();
}

TrialsView::~TrialsView() = default;

void TrialsView::buildUi() {
  auto* layout = new QVBoxLayout(this);

  // --- the bar: grouping, golden, export, messages
  auto* bar = new QHBoxLayout;
  bar->addWidget(new QLabel(tr("Group by"), this));
  group_box_ = new QComboBox(this);
  group_box_->setObjectName(QStringLiteral("trials-group-by"));
  group_box_->addItem(tr("controller"), static_cast<int>(GroupBy::Controller));
  group_box_->addItem(tr("footwear"), static_cast<int>(GroupBy::Footwear));
  group_box_->addItem(tr("tag"), static_cast<int>(GroupBy::Tag));
  group_box_->addItem(tr("rig"), static_cast<int>(GroupBy::Rig));
  group_box_->addItem(tr("operator"), static_cast<int>(GroupBy::Operator));
  group_box_->addItem(tr("none (all trials)"), static_cast<int>(GroupBy::None));
  connect(group_box_, QOverload<int>::of(&QComboBox::activated), this,
          [this](int i) { setGroupBy(static_cast<GroupBy>(group_box_->itemData(i).toInt())); });
  bar->addWidget(group_box_);
  filter_toggle_ = new QToolButton(this);
  filter_toggle_->setObjectName(QStringLiteral("trials-filter-toggle"));
  filter_toggle_->setText(tr("Filter"));
  filter_toggle_->setCheckable(true);
  filter_toggle_->setToolTip(
      tr("Show or hide the filter row: list only the trials of a rig, footwear, operator, "
         "tag, controller, profile or dates"));
  bar->addWidget(filter_toggle_);
  golden_button_ = new QPushButton(tr("Mark golden"), this);
  golden_button_->setObjectName(QStringLiteral("trials-mark-golden"));
  golden_button_->setToolTip(tr("Make the current trial the golden baseline every other trial is compared with"));
  connect(golden_button_, &QPushButton::clicked, this, [this] {
    const TrialSummary* t = model_->trialAt(table_->currentIndex().row());
    if (!t) return;
    const bool is_golden = model_->golden() && *model_->golden() == t->id;
    if (auto err = setGolden(is_golden ? std::nullopt : std::optional<TrialId>(t->id))) showMessage(*err, true);
  });
  bar->addWidget(golden_button_);
  delete_button_ = new QPushButton(tr("Delete..."), this);
  delete_button_->setObjectName(QStringLiteral("trials-delete"));
  delete_button_->setToolTip(tr("Delete the selected trials and their samples from the workspace (Delete key)"));
  connect(delete_button_, &QPushButton::clicked, this, &TrialsView::requestDeleteSelected);
  bar->addWidget(delete_button_);
  identify_button_ = new QPushButton(tr("Identify..."), this);
  identify_button_->setObjectName(QStringLiteral("trials-identify"));
  identify_button_->setToolTip(
      tr("Fit the twin's CCM parameters (friction, inertias, cables, drive lag) to the selected trials"));
  connect(identify_button_, &QPushButton::clicked, this, [this] { (void)openIdentifyDialog(); });
  bar->addWidget(identify_button_);
  sync_button_ = new QPushButton(tr("Sync..."), this);
  sync_button_->setObjectName(QStringLiteral("trials-sync"));
  sync_button_->setToolTip(tr("Push the workspace's finished trials to the lab store (File > Sync to lab store...)"));
  connect(sync_button_, &QPushButton::clicked, this, &TrialsView::syncRequested);
  bar->addWidget(sync_button_);
  export_button_ = new QToolButton(this);
  export_button_->setText(tr("Export"));
  export_button_->setPopupMode(QToolButton::InstantPopup);
  auto* menu = new QMenu(export_button_);
  const auto report = [this](const std::optional<QString>& err, const QString& what) {
    if (err)
      showMessage(*err, true);
    else
      showMessage(tr("Exported %1.").arg(what), false);
  };
  menu->addAction(tr("Comparison table as CSV..."), this, [this, report] {
    const QString f =
        QFileDialog::getSaveFileName(this, tr("Comparison CSV"), QStringLiteral("comparison.csv"), tr("CSV (*.csv)"));
    if (!f.isEmpty()) report(exportComparisonCsv(f), f);
  });
  menu->addAction(tr("Selected trials' samples as CSV..."), this, [this, report] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Folder for trial-<id>.csv"));
    if (!d.isEmpty()) report(exportSelectedSamplesCsv(d), d);
  });
  for (PlotFileFormat f : {PlotFileFormat::Png, PlotFileFormat::Svg, PlotFileFormat::Pdf})
    menu->addAction(tr("Plots as %1...").arg(plotFileSuffix(f).toUpper()), this, [this, report, f] {
      const QString d = QFileDialog::getExistingDirectory(this, tr("Folder for the plots"));
      if (!d.isEmpty()) report(exportPlots(d, f), d);
    });
  menu->addAction(tr("Report as HTML..."), this, [this, report] {
    const QString f =
        QFileDialog::getSaveFileName(this, tr("HTML report"), QStringLiteral("report.html"), tr("HTML (*.html)"));
    if (!f.isEmpty()) report(exportHtmlReport(f), f);
  });
  menu->addAction(tr("Report as PDF..."), this, [this, report] {
    const QString f =
        QFileDialog::getSaveFileName(this, tr("PDF report"), QStringLiteral("report.pdf"), tr("PDF (*.pdf)"));
    if (!f.isEmpty()) report(exportPdfReport(f), f);
  });
  export_button_->setMenu(menu);
  bar->addWidget(export_button_);
  message_ = new QLabel(this);
  message_->setObjectName(QStringLiteral("trials-message"));
  message_->setWordWrap(true);
  bar->addWidget(message_, 1);
  layout->addLayout(bar);

  // --- the filter row (hidden until asked for; a hidden row keeps filtering, the toggle says so)
  filter_bar_ = new TrialFilterBar(this);
  filter_bar_->hide();
  connect(filter_toggle_, &QToolButton::toggled, filter_bar_, &QWidget::setVisible);
  connect(filter_bar_, &TrialFilterBar::filterChanged, this, &TrialsView::applyFilter);
  layout->addWidget(filter_bar_);

  // --- the delete confirmation: inline, never modal (the E-stop must stay reachable while it asks)
  confirm_bar_ = new QFrame(this);
  confirm_bar_->setObjectName(QStringLiteral("trials-delete-confirm"));
  confirm_bar_->setFrameShape(QFrame::StyledPanel);
  confirm_bar_->setStyleSheet(QStringLiteral("QFrame#trials-delete-confirm { background: #fdecea; }"));
  auto* confirm = new QHBoxLayout(confirm_bar_);
  confirm->setContentsMargins(8, 4, 8, 4);
  confirm_text_ = new QLabel(confirm_bar_);
  confirm_text_->setWordWrap(true);
  confirm->addWidget(confirm_text_, 1);
  confirm_delete_ = new QPushButton(tr("Delete"), confirm_bar_);
  confirm_delete_->setObjectName(QStringLiteral("trials-delete-yes"));
  cancel_delete_ = new QPushButton(tr("Cancel"), confirm_bar_);
  cancel_delete_->setObjectName(QStringLiteral("trials-delete-no"));
  confirm->addWidget(confirm_delete_);
  confirm->addWidget(cancel_delete_);
  connect(confirm_delete_, &QPushButton::clicked, this, [this] {
    const std::vector<TrialId> ids = pending_delete_;
    hideDeleteConfirmation();
    if (auto err = deleteTrials(ids)) showMessage(*err, true);
  });
  connect(cancel_delete_, &QPushButton::clicked, this, [this] {
    hideDeleteConfirmation();
    showMessage(tr("Nothing was deleted."), false);
  });
  confirm_bar_->hide();
  layout->addWidget(confirm_bar_);

  // --- trials (left) and comparison (right) above, the plots below
  auto* vsplit = new QSplitter(Qt::Vertical, this);
  auto* top = new QSplitter(Qt::Horizontal, vsplit);
  auto* list_box = new QWidget(top);
  auto* list_layout = new QVBoxLayout(list_box);
  list_layout->setContentsMargins(0, 0, 0, 0);
  model_ = new TrialListModel(this);
  table_ = new QTableView(list_box);
  table_->setObjectName(QStringLiteral("trials-table"));
  table_->setModel(model_);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::ExtendedSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->installEventFilter(this);  // the Delete key
  list_layout->addWidget(table_, 1);
  auto* edit = new QHBoxLayout;
  edit->addWidget(new QLabel(tr("Notes"), list_box));
  notes_edit_ = new QLineEdit(list_box);
  notes_edit_->setObjectName(QStringLiteral("trials-notes"));
  edit->addWidget(notes_edit_, 2);
  edit->addWidget(new QLabel(tr("Tags"), list_box));
  tags_edit_ = new QLineEdit(list_box);
  tags_edit_->setObjectName(QStringLiteral("trials-tags"));
  tags_edit_->setPlaceholderText(tr("comma separated"));
  edit->addWidget(tags_edit_, 1);
  save_edit_ = new QPushButton(tr("Save"), list_box);
  connect(save_edit_, &QPushButton::clicked, this, [this] {
    const TrialSummary* t = model_->trialAt(table_->currentIndex().row());
    if (!t) return;
    if (auto err = editTrial(t->id, notes_edit_->text(), parseTags(tags_edit_->text()))) showMessage(*err, true);
  });
  edit->addWidget(save_edit_);
  list_layout->addLayout(edit);
  QWidget* list_titled = titled(tr("Trials in the workspace"), list_box, nullptr, top);
  list_title_ = list_titled->findChild<QLabel*>(QString(), Qt::FindDirectChildrenOnly);
  top->addWidget(list_titled);
  auto* comparison_box = new QWidget(top);
  auto* comparison_layout = new QVBoxLayout(comparison_box);
  comparison_layout->setContentsMargins(0, 0, 0, 0);
  differs_ = new QLabel(comparison_box);
  differs_->setObjectName(QStringLiteral("comparison-differs"));
  differs_->setWordWrap(true);
  differs_->hide();
  comparison_layout->addWidget(differs_);
  comparison_table_ = new ComparisonTable(comparison_box);
  comparison_layout->addWidget(comparison_table_, 1);
  top->addWidget(titled(tr("Comparison (paper's Table 3 form)"), comparison_box, nullptr, top));
  top->setStretchFactor(0, 2);
  top->setStretchFactor(1, 3);
  top->setSizes({560, 940});  // the comparison has the more columns

  auto* plots = new QSplitter(Qt::Horizontal, vsplit);
  overlay_ = new TrialOverlayPlot(plots);
  auto* overlay_controls = new QWidget(plots);
  auto* oc = new QHBoxLayout(overlay_controls);
  oc->setContentsMargins(0, 0, 0, 0);
  overlay_joint_ = jointBox(overlay_controls);
  overlay_quantity_ = new QComboBox(overlay_controls);
  overlay_quantity_->setObjectName(QStringLiteral("trials-overlay-quantity"));
  for (TrialOverlayPlot::Quantity q : TrialOverlayPlot::allQuantities())
    overlay_quantity_->addItem(TrialOverlayPlot::quantityName(q), static_cast<int>(q));
  oc->addWidget(overlay_joint_);
  oc->addWidget(overlay_quantity_);
  connect(overlay_joint_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
    overlay_->setJoint(kAllJoints[static_cast<std::size_t>(overlay_joint_->itemData(i).toInt())]);
  });
  connect(overlay_quantity_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
    overlay_->setQuantity(static_cast<TrialOverlayPlot::Quantity>(overlay_quantity_->itemData(i).toInt()));
  });
  plots->addWidget(titled(tr("Overlay"), overlay_, overlay_controls, plots));

  cycles_ = new GaitCyclePlot(plots);
  auto* cycle_controls = new QWidget(plots);
  auto* cc = new QHBoxLayout(cycle_controls);
  cc->setContentsMargins(0, 0, 0, 0);
  cycle_trial_box_ = new QComboBox(cycle_controls);
  cycle_trial_box_->setObjectName(QStringLiteral("trials-cycle-trial"));
  cycle_joint_ = jointBox(cycle_controls);
  cc->addWidget(cycle_trial_box_);
  cc->addWidget(cycle_joint_);
  connect(cycle_trial_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int) { updateGaitCycleView(); });
  connect(cycle_joint_, QOverload<int>::of(&QComboBox::activated), this, [this](int) { updateGaitCycleView(); });
  // The gait cycles and the hysteresis share a place, as tabs.
  results_ = new IdentificationResults(this);
  cycle_tabs_ = new QTabWidget(plots);
  cycle_tabs_->setObjectName(QStringLiteral("trials-cycle-tabs"));
  cycle_tabs_->setDocumentMode(true);
  cycle_tabs_->addTab(titled(tr("Gait cycles"), cycles_, cycle_controls, cycle_tabs_), tr("Gait cycles"));
  hysteresis_ = new HysteresisView(workspace_, *results_, cycle_tabs_);
  cycle_tabs_->addTab(hysteresis_, tr("Hysteresis"));
  plots->addWidget(cycle_tabs_);

  bars_ = new RmseBarChart(plots);
  // Qwt plots take their size hint as their minimum; here they share the room.
  for (QwtPlot* p : std::initializer_list<QwtPlot*>{overlay_, cycles_, bars_, hysteresis_->plot()}) {
    p->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    p->setMinimumSize(240, 200);
    // Right click: this plot alone as PNG, SVG or PDF.
    p->setContextMenuPolicy(Qt::CustomContextMenu);
    connect(p, &QWidget::customContextMenuRequested, this, [this, p](const QPoint& at) {
      QMenu m;
      for (PlotFileFormat f : {PlotFileFormat::Png, PlotFileFormat::Svg, PlotFileFormat::Pdf})
        m.addAction(tr("Export this plot as %1...").arg(plotFileSuffix(f).toUpper()), this, [this, p, f] {
          const QString file = QFileDialog::getSaveFileName(
              this, tr("Export plot"), p->objectName() + QLatin1Char('.') + plotFileSuffix(f),
              tr("%1 (*.%2)").arg(plotFileSuffix(f).toUpper(), plotFileSuffix(f)));
          if (file.isEmpty()) return;
          if (auto err = exportPlot(*p, file, f, QSize(900, 520)))
            showMessage(*err, true);
          else
            showMessage(tr("Exported %1.").arg(file), false);
        });
      m.exec(p->mapToGlobal(at));
    });
  }
  plots->addWidget(titled(tr("RMSE per trial"), bars_, nullptr, plots));
  plots->setStretchFactor(0, 3);
  plots->setStretchFactor(1, 2);
  plots->setStretchFactor(2, 2);
  vsplit->addWidget(top);
  vsplit->addWidget(plots);
  vsplit->setStretchFactor(0, 2);
  vsplit->setStretchFactor(1, 3);
  layout->addWidget(vsplit, 1);

  connect(table_->selectionModel(), &QItemSelectionModel::selectionChanged, this, &TrialsView::updateSelection);
  // The bar asks about the trials selected when it was opened: another selection closes it.
  connect(table_->selectionModel(), &QItemSelectionModel::selectionChanged, this, [this] { hideDeleteConfirmation(); });
  connect(table_->selectionModel(), &QItemSelectionModel::currentRowChanged, this, &TrialsView::updateEditor);
}

void TrialsView::showStoreKind() {
  // A lab store is browsed, never synced from; a workspace file is what the rig pushes.
  const bool lab = workspace_.isLabStore();
  sync_button_->setVisible(!lab && sync_offered_);
  if (lab) filter_toggle_->setChecked(true);             // hundreds of trials of several rigs
  table_->setColumnHidden(TrialListModel::Synced, lab);  // a workspace's record of its pushes
  if (list_title_)
    list_title_->setText(
        QStringLiteral("<b>%1</b>").arg(lab ? tr("Trials in the lab store") : tr("Trials in the workspace")));
}

void TrialsView::setSyncOffered(bool offered) {
  sync_offered_ = offered;
  showStoreKind();
}

void TrialsView::showMessage(const QString& text, bool error) {
  message_->setText(text);
  message_->setStyleSheet(error ? QStringLiteral("color: #b71c1c;") : QStringLiteral("color: #2e7d32;"));
  if (error) Q_EMIT errorShown(text);
}

void TrialsView::hideDeleteConfirmation() {
  pending_delete_.clear();
  confirm_bar_->hide();
}

bool TrialsView::eventFilter(QObject* watched, QEvent* event) {
  if (watched == table_ && event->type() == QEvent::KeyPress) {
    const auto* key = static_cast<QKeyEvent*>(event);
    if (key->key() == Qt::Key_Delete && key->modifiers() == Qt::NoModifier) {
      requestDeleteSelected();
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

void TrialsView::applyFilter() {
  const TrialFilter f = filter_bar_->filter();
  if (!TrialFilterBar::sameFilter(f, model_->filter())) {
    const std::vector<TrialId> keep = selectedTrials();
    hideDeleteConfirmation();  // it asked about trials the filter may hide now
    {
      const QSignalBlocker block(table_->selectionModel());
      model_->setFilter(f);
    }
    selectTrials(keep);  // those still shown
  }
  updateFilterCounts();
}

void TrialsView::updateFilterCounts() {
  const int shown = model_->rowCount(), total = static_cast<int>(model_->allTrials().size());
  filter_bar_->setCounts(shown, total);
  filter_toggle_->setText(model_->filter().empty() ? tr("Filter") : tr("Filter: %1 of %2").arg(shown).arg(total));
}

std::optional<QString> TrialsView::whyNotDeletable(TrialId id) const {
  const TrialSummary* t = model_->findTrial(id);
  if (!t) return tr("trial #%1 is not in the workspace").arg(id.value);
  if (model_->golden() && *model_->golden() == id)
    return tr("trial #%1 is the golden baseline: clear its golden mark first").arg(id.value);
  if (t->status == TrialStatus::Recording) return tr("trial #%1 is being recorded: stop the trial first").arg(id.value);
  return std::nullopt;
}

void TrialsView::requestDeleteSelected() {
  const std::vector<TrialId> ids = selectedTrials();
  hideDeleteConfirmation();
  if (ids.empty()) {
    showMessage(tr("Select the trials to delete first."), true);
    return;
  }
  for (TrialId id : ids)
    if (auto why = whyNotDeletable(id)) {
      showMessage(tr("Nothing was deleted: %1.").arg(*why), true);
      return;
    }
  QStringList names;
  std::uint64_t samples = 0;
  for (TrialId id : ids) {
    names << tr("#%1").arg(id.value);
    if (const TrialSummary* t = model_->findTrial(id)) samples += t->sample_count;
  }
  confirm_text_->setText(tr("Delete trial(s) %1 and their %2 samples from the workspace? This cannot be undone.")
                             .arg(names.join(QStringLiteral(", ")))
                             .arg(samples));
  pending_delete_ = ids;
  confirm_bar_->show();
  cancel_delete_->setFocus();  // Enter does not delete by accident
}

std::optional<QString> TrialsView::deleteTrials(const std::vector<TrialId>& ids) {
  const auto store = workspace_.store();
  if (!store) return tr("no workspace is open");
  for (TrialId id : ids)
    if (auto why = whyNotDeletable(id)) return tr("Nothing was deleted: %1.").arg(*why);
  QStringList done;
  for (TrialId id : ids) {
    try {
      store->deleteTrial(id);
    } catch (const std::exception& e) {
      cache_.forget(id);
      workspace_.notifyTrialsChanged();
      return done.isEmpty()
                 ? QString::fromStdString(e.what())
                 : tr("Deleted %1; then: %2").arg(done.join(QStringLiteral(", ")), QString::fromStdString(e.what()));
    }
    cache_.forget(id);
    done << tr("#%1").arg(id.value);
  }
  workspace_.notifyTrialsChanged();
  showMessage(tr("Deleted trial(s) %1.").arg(done.join(QStringLiteral(", "))), false);
  return std::nullopt;
}

void TrialsView::reload() {
  const std::vector<TrialId> keep = selectedTrials();
  const auto store = workspace_.store();
  std::vector<TrialSummary> trials;
  std::optional<TrialId> golden;
  if (store) {
    try {
      trials = store->listTrials();
      golden = goldenTrial(*store);
    } catch (const std::exception& e) {
      showMessage(QString::fromStdString(e.what()), true);
    }
  }
  // A trial still recording, or one whose samples changed, is read again when it is selected next.
  for (const TrialSummary& t : trials)
    if (t.status == TrialStatus::Recording) cache_.forget(t.id);
  {
    // The combos follow the list (a choice no trial has any more goes back to "any").
    const QSignalBlocker block_bar(filter_bar_);
    filter_bar_->setTrials(trials);
  }
  {
    const QSignalBlocker block(table_->selectionModel());
    model_->setFilter(filter_bar_->filter());
    model_->setTrials(std::move(trials), golden);
  }
  updateFilterCounts();
  selectTrials(keep);
}

void TrialsView::selectTrials(const std::vector<TrialId>& ids) {
  QItemSelection sel;
  int current = -1;
  for (TrialId id : ids) {
    const int row = model_->rowOf(id);
    if (row < 0) continue;
    sel.select(model_->index(row, 0), model_->index(row, TrialListModel::kColumns - 1));
    if (current < 0) current = row;
  }
  {
    const QSignalBlocker block(table_->selectionModel());
    table_->selectionModel()->select(sel, QItemSelectionModel::ClearAndSelect);
    if (current >= 0)
      table_->selectionModel()->setCurrentIndex(model_->index(current, 0), QItemSelectionModel::NoUpdate);
  }
  updateEditor();
  updateSelection();
}

std::vector<TrialId> TrialsView::selectedTrials() const {
  std::vector<TrialId> ids;
  if (!table_ || !table_->selectionModel()) return ids;
  QModelIndexList rows = table_->selectionModel()->selectedRows();
  std::sort(rows.begin(), rows.end(), [](const QModelIndex& a, const QModelIndex& b) { return a.row() < b.row(); });
  for (const QModelIndex& i : rows)
    if (const TrialSummary* t = model_->trialAt(i.row())) ids.push_back(t->id);
  return ids;
}

void TrialsView::setGroupBy(GroupBy g) {
  group_by_ = g;
  const int i = group_box_->findData(static_cast<int>(g));
  if (i >= 0) group_box_->setCurrentIndex(i);
  updateSelection();
}

std::optional<QString> TrialsView::setGolden(std::optional<TrialId> id) {
  const auto store = workspace_.store();
  if (!store) return tr("no workspace is open");
  try {
    if (id)
      setGoldenTrial(*store, *id);
    else
      clearGoldenTrial(*store);
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
  for (const TrialSummary& t : model_->allTrials()) cache_.forget(t.id);  // the tags are part of the summaries
  workspace_.notifyTrialsChanged();
  return std::nullopt;
}

std::optional<QString> TrialsView::editTrial(TrialId id, const QString& notes, const QStringList& tags) {
  const auto store = workspace_.store();
  if (!store) return tr("no workspace is open");
  try {
    std::vector<std::string> t;
    for (const QString& s : tags)
      if (s.toStdString() != kGoldenTag) t.push_back(s.toStdString());
    // The golden mark is a tag: editing the tags keeps it.
    if (model_->golden() && *model_->golden() == id) t.emplace_back(kGoldenTag);
    store->setNotes(id, notes.toStdString());
    store->setTags(id, t);
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
  cache_.forget(id);
  workspace_.notifyTrialsChanged();
  showMessage(tr("Trial #%1 saved.").arg(id.value), false);
  return std::nullopt;
}

void TrialsView::updateEditor() {
  const TrialSummary* t = model_->trialAt(table_->currentIndex().row());
  const auto store = workspace_.store();
  notes_edit_->setEnabled(t != nullptr);
  tags_edit_->setEnabled(t != nullptr);
  save_edit_->setEnabled(t != nullptr);
  delete_button_->setEnabled(t != nullptr);
  identify_button_->setEnabled(!selectedTrials().empty());
  if (!t || !store) {
    notes_edit_->clear();
    tags_edit_->clear();
    return;
  }
  QStringList tags;
  for (const auto& s : t->tags)
    if (s != kGoldenTag) tags << QString::fromStdString(s);
  tags_edit_->setText(tags.join(QStringLiteral(", ")));
  try {
    notes_edit_->setText(QString::fromStdString(store->meta(t->id).notes));
  } catch (const std::exception& e) {
    showMessage(QString::fromStdString(e.what()), true);
  }
  const bool golden = model_->golden() && *model_->golden() == t->id;
  golden_button_->setText(golden ? tr("Clear golden") : tr("Mark golden"));
}

void TrialsView::updateSelection() {
  QElapsedTimer clock;
  clock.start();
  qint64 load_ns = 0, compare_ns = 0;
  const auto store = workspace_.store();
  const std::vector<TrialId> ids = selectedTrials();
  selected_.clear();
  comparison_.reset();
  if (store && !ids.empty()) {
    try {
      std::vector<std::shared_ptr<CachedTrial>> trials;
      for (TrialId id : ids) trials.push_back(cache_.get(*store, id));
      std::shared_ptr<CachedTrial> golden;
      if (const auto g = model_->golden())
        if (std::none_of(trials.begin(), trials.end(), [&](const auto& t) { return t->id() == *g; }))
          golden = cache_.get(*store, *g);
      selected_.assign(trials.begin(), trials.end());
      load_ns = clock.nsecsElapsed();
      // hrec's comparison over the trials in memory (the same figures compareTrials gives from the store).
      // It takes the trials by value in a vector: they are lent (moved) to it and given back, not copied.
      std::vector<rrf::LoadedTrial> loaded;
      rrf::LoadedTrial golden_data;
      loaded.reserve(trials.size());
      for (const auto& t : trials) loaded.push_back(t->lend());
      if (golden) golden_data = golden->lend();
      struct GiveBack {
        std::vector<std::shared_ptr<CachedTrial>>& trials;
        std::vector<rrf::LoadedTrial>& loaded;
        std::shared_ptr<CachedTrial>& golden;
        rrf::LoadedTrial& golden_data;
        ~GiveBack() {
          for (std::size_t i = 0; i < loaded.size(); ++i) trials[i]->giveBack(std::move(loaded[i]));
          if (golden) golden->giveBack(std::move(golden_data));
        }
      } give_back{trials, loaded, golden, golden_data};
      const rrf::LoadedTrial* baseline = nullptr;
      if (const auto g = model_->golden()) {
        const auto it = std::find_if(loaded.begin(), loaded.end(), [&](const auto& l) { return l.summary.id == *g; });
        baseline = it != loaded.end() ? &*it : (golden ? &golden_data : nullptr);
      }
      ComparisonOptions options;
      options.group_by = group_by_;
      comparison_ = compareLoadedTrials(loaded, options, baseline);
      compare_ns = clock.nsecsElapsed();
    } catch (const std::exception& e) {
      selected_.clear();
      comparison_.reset();
      showMessage(tr("The selection cannot be compared: %1").arg(QString::fromStdString(e.what())), true);
    }
  }
  differs_->setVisible(comparison_ && !comparison_->differs_in.empty());
  if (comparison_ && !comparison_->differs_in.empty()) {
    bool group_mixed = false;
    for (const ComparisonGroup& g : comparison_->groups) group_mixed = group_mixed || !g.differs_in.empty();
    differs_->setText(tr("The compared trials differ in: %1.%2")
                          .arg(QString::fromStdString(setupAspectList(comparison_->differs_in)),
                               group_mixed ? tr(" Some groups mix them (see the warning rows).") : QString()));
    differs_->setStyleSheet(group_mixed ? QStringLiteral("color: #8a4b00; font-weight: bold;")
                                        : QStringLiteral("color: #555;"));
  }
  if (comparison_) {
    comparison_table_->setComparison(*comparison_);
    bars_->setComparison(*comparison_);
  } else {
    comparison_table_->clearComparison();
    bars_->clearComparison();
  }
  overlay_->setTrials(selected_);
  {
    const QSignalBlocker block(cycle_trial_box_);
    const QVariant keep = cycle_trial_box_->currentData();
    cycle_trial_box_->clear();
    for (const auto& t : selected_)
      cycle_trial_box_->addItem(t->label(), QVariant::fromValue<qlonglong>(t->id().value));
    const int i = cycle_trial_box_->findData(keep);
    cycle_trial_box_->setCurrentIndex(i >= 0 ? i : 0);
  }
  updateGaitCycleView();
  {
    std::vector<HysteresisView::TrialChoice> choices;
    for (const auto& t : selected_)
      choices.push_back({t->id(), t->label(), parseStoredTrialConfig(t->meta().config_json).reference_period_s,
                         t->summary().last_t_s});
    hysteresis_->setTrials(choices);
  }
  identify_button_->setEnabled(!ids.empty());
  const qint64 fill_ns = clock.nsecsElapsed();
  // Painted now, so the time below is the whole way from the selection to the pixels.
  for (QWidget* w : std::initializer_list<QWidget*>{comparison_table_->viewport(), overlay_, cycles_, bars_})
    if (w->isVisible()) w->repaint();
  const qint64 end_ns = clock.nsecsElapsed();
  if (compare_ns == 0) compare_ns = load_ns;
  timings_ = Timings{1e-6 * static_cast<double>(load_ns), 1e-6 * static_cast<double>(compare_ns - load_ns),
                     1e-6 * static_cast<double>(fill_ns - compare_ns), 1e-6 * static_cast<double>(end_ns - fill_ns),
                     1e-6 * static_cast<double>(end_ns)};
  Q_EMIT selectionUpdated();
}

IdentifyDialog* TrialsView::openIdentifyDialog() {
  const std::vector<TrialId> ids = selectedTrials();
  if (ids.empty()) {
    showMessage(tr("Select the trials to identify from first."), true);
    return nullptr;
  }
  if (!identify_dialog_) {
    identify_dialog_ = new IdentifyDialog(workspace_, *results_, this);
    identify_dialog_->setWindowFlag(Qt::Window);
    connect(identify_dialog_, &IdentifyDialog::segmentChanged, hysteresis_, &HysteresisView::setSegmentSeconds);
  }
  // A running fit keeps its trials; the offer changes only when none runs.
  if (!identify_dialog_->fitRunning()) {
    std::vector<TrialSummary> trials;
    for (TrialId id : ids)
      if (const TrialSummary* t = model_->findTrial(id)) trials.push_back(*t);
    identify_dialog_->setTrials(trials);
  }
  identify_dialog_->show();
  identify_dialog_->raise();
  identify_dialog_->activateWindow();
  return identify_dialog_;
}

void TrialsView::showHysteresis() { cycle_tabs_->setCurrentWidget(hysteresis_); }

void TrialsView::updateGaitCycleView() {
  const int i = cycle_trial_box_->currentIndex();
  const std::size_t idx = i < 0 ? 0 : static_cast<std::size_t>(i);
  cycles_->setJoint(kAllJoints[static_cast<std::size_t>(cycle_joint_->currentData().toInt())]);
  cycles_->setTrial(idx < selected_.size() ? selected_[idx] : nullptr, idx);
}

// ------------------------------------------------------------------------------------------ export

std::optional<QString> TrialsView::exportComparisonCsv(const QString& path) const {
  if (!comparison_) return tr("could not write '%1': no trials are selected").arg(path);
  std::ostringstream out;
  writeComparisonCsv(out, *comparison_, ExportUnit::Degrees);
  return writeFileBytes(path, bytesOf(out));
}

std::optional<QString> TrialsView::exportSelectedSamplesCsv(const QString& path, QStringList* written) const {
  if (selected_.empty()) return tr("could not write '%1': no trials are selected").arg(path);
  const bool single_file = selected_.size() == 1 && path.endsWith(QStringLiteral(".csv"), Qt::CaseInsensitive);
  for (const auto& t : selected_) {
    const QString file = single_file ? path : QDir(path).filePath(QStringLiteral("trial-%1.csv").arg(t->id().value));
    std::ostringstream out;
    writeSamplesCsv(out, t->samples(), ExportUnit::Si);
    if (auto err = writeFileBytes(file, bytesOf(out))) return err;
    if (written) written->push_back(file);
  }
  return std::nullopt;
}

std::optional<QString> TrialsView::exportPlots(const QString& folder, PlotFileFormat format,
                                               QStringList* written) const {
  const std::pair<const QwtPlot*, const char*> plots[] = {
      {overlay_, "overlay"}, {cycles_, "gait-cycles"}, {bars_, "rmse-bars"}};
  for (const auto& [plot, name] : plots) {
    const QString file =
        QDir(folder).filePath(QStringLiteral("%1.%2").arg(QString::fromLatin1(name), plotFileSuffix(format)));
    if (auto err = exportPlot(*plot, file, format, QSize(900, 520))) return err;
    if (written) written->push_back(file);
  }
  return std::nullopt;
}

std::vector<TrialsView::RenderedPlot> TrialsView::renderPlots() const {
  return {
      {QStringLiteral("overlay.png"), overlay_->title().text(),
       renderPlot(*overlay_, PlotFileFormat::Png, QSize(900, 480))},
      {QStringLiteral("gait-cycles.png"), cycles_->title().text(),
       renderPlot(*cycles_, PlotFileFormat::Png, QSize(900, 480))},
      {QStringLiteral("rmse-bars.png"), bars_->title().text(),
       renderPlot(*bars_, PlotFileFormat::Png, QSize(900, 420))},
  };
}

std::optional<QString> TrialsView::exportHtmlReport(const QString& html_path) const {
  if (!comparison_) return tr("could not write '%1': no trials are selected").arg(html_path);
  const QFileInfo info(html_path);
  // The plots go beside the report in <name>_files/, referenced relatively.
  const QString files_name = info.completeBaseName() + QStringLiteral("_files");
  const QDir files_dir(info.absoluteDir().filePath(files_name));
  if (!files_dir.exists() && !QDir().mkpath(files_dir.absolutePath()))
    return tr("could not write '%1': cannot create the folder '%2'").arg(html_path, files_dir.absolutePath());
  HtmlReportOptions options;
  options.workspace = workspace_.path().toStdString();
  for (const RenderedPlot& p : renderPlots()) {
    if (auto err = writeFileBytes(files_dir.filePath(p.name), p.png)) return err;
    options.images.push_back(
        ReportImage{(files_name + QLatin1Char('/') + p.name).toStdString(), p.caption.toStdString()});
  }
  for (const auto& t : selected_)
    options.gait_cycles.push_back(ReportTrialCycles{t->id(), t->label().toStdString(), t->gaitCycles()});
  std::ostringstream out;
  try {
    writeHtmlReport(out, *comparison_, options);
  } catch (const std::exception& e) {
    return tr("could not write '%1': %2").arg(html_path, QString::fromStdString(e.what()));
  }
  return writeFileBytes(html_path, bytesOf(out));
}

std::optional<QString> TrialsView::exportPdfReport(const QString& pdf_path) const {
  if (!comparison_) return tr("could not write '%1': no trials are selected").arg(pdf_path);
  // The comparison as text (QTextDocument draws no inline SVG: the report's own charts are left out,
  // the plots below show the same), then the three plots drawn into the PDF under their headings.
  HtmlReportOptions options;
  options.workspace = workspace_.path().toStdString();
  options.rmse_bar_chart = false;
  std::ostringstream out;
  try {
    writeHtmlReport(out, *comparison_, options);
  } catch (const std::exception& e) {
    return tr("could not write '%1': %2").arg(pdf_path, QString::fromStdString(e.what()));
  }
  const auto heading = [](const QwtPlot* p, const QString& what) {
    const QString t = p->title().text();
    return t.isEmpty() ? what : what + QStringLiteral(": ") + t;
  };
  const std::vector<PdfReportPlot> plots = {{heading(overlay_, tr("Overlay")), overlay_},
                                            {heading(cycles_, tr("Gait cycles")), cycles_},
                                            {heading(bars_, tr("RMSE per trial")), bars_}};
  const PdfReport pdf =
      renderPdfReport(QString::fromStdString(options.title), QString::fromStdString(out.str()), plots);
  return writeFileBytes(pdf_path, pdf.bytes);
}

}  // namespace rrf::gui
