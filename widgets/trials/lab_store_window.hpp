#pragma once
// A window on the lab store ("Lab store - lab store db.lab:5432/rrf"): its own Workspace over the
// PostgreSQL TrialStore and a Trials view on it, to browse every rig's trials, compare them, export
// them and mark a golden trial as the login's roles permit (a refusal shows the store's message, as
// every other store error in the view). Nothing is recorded here: the main window records into its
// local workspace and File > Sync to lab store... pushes the finished trials.
//
// The view reads the lab store on the GUI thread, as it reads a workspace file: a slow server holds the
// GUI thread for as long as a query takes, as a slow disk would (the engine's control thread does not
// wait on the GUI).
//
// GUI thread only.
#include <QString>
#include <QWidget>
#include <memory>

#include "trials/workspace.hpp"

class QLabel;

namespace rrf::gui {

class TrialsView;

class LabStoreWindow : public QWidget {
  Q_OBJECT
 public:
  explicit LabStoreWindow(QWidget* parent = nullptr);
  ~LabStoreWindow() override;

  // Shows this store (already open, at this location).
  void setStore(std::shared_ptr<TrialStore> store, const QString& location);

  Workspace& workspace() { return workspace_; }
  TrialsView* trialsView() const { return view_; }
  QLabel* headerLabel() const { return header_; }

 private:
  Workspace workspace_;
  QLabel* header_ = nullptr;
  TrialsView* view_ = nullptr;
};

}  // namespace rrf::gui
