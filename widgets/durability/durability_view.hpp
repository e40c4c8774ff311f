#pragma once
// The workbench's Durability tab: a long footwear durability run (docs/footwear.md "Durability runs",
// docs/user-guide.md "Durability runs") driven from the GUI, in real time on the rig or the twin.
//
// - Open protocol... reads a protocol file (footwear/durability_protocol.hpp; a refusal is shown in red
//   with the file and the key). A protocol that names a profile has it loaded into the Profile panel and
//   used (Profile panel > Use), the way the panel loads a profile file; Start and Resume load and use it
//   again, so a run always runs its protocol's profile. The tab shows the protocol, the cycles it plans
//   at the stride of the profile in use, its pauses, its raw-sample policy and the disk the run needs
//   (durabilityDiskEstimate, as rrf-trial) against the free space.
// - Start creates the run in the workspace's DurabilityLog (its own connection to the workspace file),
//   sets hybrid mode (and the protocol's controller), arms and starts the engine (Operate's own calls);
//   each segment is one trial recorded by the window's TrialRecording with a DurabilitySegmentFilter between
//   the hub and the recorder. At a planned pause, or Pause / Stop by the operator, the engine is stopped
//   at the next cycle boundary (as well as the frame timer can: within one frame of it), the segment
//   finished and the run set 'paused' / 'stopped'; a pause shows its prompt in a banner on the tab (never
//   a modal box: the E-stop stays in reach). A trip ends the run 'failed' with its reason. Resume (or
//   Resume selected, for a run found 'interrupted', 'stopped', 'paused' or 'failed') starts a new segment;
//   its cycle numbers continue the run's.
// - Progress and trends: cycles done of planned, time left, segment, raw cycles kept; live plots of
//   bending stiffness (N m/deg), energy loop (J) and contact command RMS (N m) per cycle, with the
//   baseline band of the rule that watches each (TrendState); the notices as they come (warnings red).
// - Export: the footwear report as HTML, PDF (the HTML through QTextDocument with the trend plots drawn
//   by Qwt) and the per-cycle CSV.
//
// GUI thread only. refresh() is called by the window's frame timer after the hub is pumped.
#include <QString>
#include <QWidget>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "footwear/durability_protocol.hpp"
#include "trial/store/durability_log.hpp"
#include "trial/trial_metadata.hpp"
#include "trials/trial_recording.hpp"
#include "trials/workspace.hpp"

class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace rrf::gui {

class ControlPanel;
class CycleTrendPlot;
class DurabilitySegmentFilter;
class ProfilePanel;
class WorkbenchSession;

class DurabilityView : public QWidget {
  Q_OBJECT
 public:
  struct Hooks {
    ProfilePanel* profile = nullptr;          // where a protocol's profile is loaded and used
    ControlPanel* control = nullptr;          // shows the mode and law the run sets
    std::function<TrialContext()> context;    // operator, footwear, profile in use (the window's)
    std::function<QString()> gains_set_name;  // for the run's setup record
    QString resources_dir;                    // protocols/ there is where Open protocol... starts
  };
  DurabilityView(WorkbenchSession& session, Workspace& workspace, TrialRecording& recording, Hooks hooks,
                 QWidget* parent = nullptr);
  ~DurabilityView() override;

  // Reads a protocol (false with the message shown in red). Not while a segment runs.
  bool openProtocol(const QString& path);
  // The buttons' actions; false with the reason shown when refused.
  bool startRun();
  bool pauseRun();   // at the end of the cycle in progress
  bool resumeRun();  // the current run, or the one selected in the list
  bool resumeRunId(std::int64_t run);
  bool stopRun();  // at the end of the cycle in progress; a paused run is set 'stopped' at once
  // One frame: start an armed segment, stop at the planned cycle, conclude a finished segment, update
  // progress, plots and notices.
  void refresh();

  // Exports of a run (the current one when run is 0); the error, or nothing.
  std::optional<QString> exportHtml(const QString& path, std::int64_t run = 0);
  std::optional<QString> exportCsv(const QString& path, std::int64_t run = 0);
  std::optional<QString> exportPdf(const QString& path, std::int64_t run = 0);

  bool segmentActive() const noexcept { return phase_ != Phase::Idle; }
  std::int64_t currentRun() const noexcept { return run_; }
  const std::optional<DurabilityProtocol>& protocol() const noexcept { return protocol_; }
  DurabilityLog* log() const noexcept { return log_.get(); }
  void reloadRuns();

  QPushButton* openButton() const { return open_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* pauseButton() const { return pause_; }
  QPushButton* resumeButton() const { return resume_; }
  QPushButton* stopButton() const { return stop_; }
  QPushButton* resumeSelectedButton() const { return resume_selected_; }
  QLabel* protocolLabel() const { return summary_; }
  QLabel* diskLabel() const { return disk_; }
  QLabel* errorLabel() const { return error_; }
  QLabel* bannerLabel() const { return banner_; }
  QLabel* progressLabel() const { return progress_; }
  QListWidget* noticeList() const { return notices_; }
  QTableWidget* runTable() const { return runs_; }
  const std::array<CycleTrendPlot*, 3>& plots() const { return plots_; }

 Q_SIGNALS:
  // Something the operator must see wherever they look (a pause's prompt, the end, a failure).
  void attention(const QString& text, bool warning);

 private:
  enum class Phase { Idle, Arming, Running };
  void buildUi();
  void openLog();
  void showError(const QString& text);
  void clearError();
  void showBanner(const QString& text, const char* colour);
  void addNotice(const QString& text, NoticeKind kind, std::uint64_t cycle);
  void updateSummary();
  void updateButtons();
  void updateProgress();
  void updateBands();
  std::optional<QString> applyProtocolSetup(const DurabilityProtocol& p);
  bool beginSegment(std::int64_t run, const DurabilityProtocol& p, bool new_run);
  void concludeSegment();
  void loadPlots(std::int64_t run);
  void appendCycle(const StoredCycle& c);
  std::int64_t selectedRun() const;
  std::optional<QString> exportReport(const QString& path, std::int64_t run, int kind);

  WorkbenchSession& session_;
  Workspace& workspace_;
  TrialRecording& recording_;
  Hooks hooks_;
  std::unique_ptr<DurabilityLog> log_;
  std::optional<DurabilityProtocol> protocol_;  // the protocol opened (a new run)
  QString protocol_path_;
  // The run in hand (0: none) and its protocol.
  std::int64_t run_ = 0;
  std::optional<DurabilityProtocol> run_protocol_;
  std::uint64_t planned_ = 0;
  double stride_s_ = 0.0;
  std::optional<std::pair<std::uint64_t, std::string>> planned_pause_;  // the segment's planned pause
  std::unique_ptr<DurabilitySegmentFilter> segment_;
  Phase phase_ = Phase::Idle;
  bool stop_sent_ = false;
  enum class Request { None, Pause, Stop } request_ = Request::None;
  std::uint64_t request_at_ = 0;  // cycles done when the operator asked
  std::size_t notices_seen_ = 0;
  std::uint64_t raw_kept_before_ = 0;

  QLabel* banner_ = nullptr;
  QPushButton* open_ = nullptr;
  QLabel* path_ = nullptr;
  QLabel* summary_ = nullptr;
  QLabel* disk_ = nullptr;
  QLabel* error_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* pause_ = nullptr;
  QPushButton* resume_ = nullptr;
  QPushButton* stop_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QLabel* progress_ = nullptr;
  QListWidget* notices_ = nullptr;
  QTableWidget* runs_ = nullptr;
  QPushButton* resume_selected_ = nullptr;
  QPushButton* export_html_ = nullptr;
  QPushButton* export_pdf_ = nullptr;
  QPushButton* export_csv_ = nullptr;
  std::array<CycleTrendPlot*, 3> plots_{};
};

}  // namespace rrf::gui
