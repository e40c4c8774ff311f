#pragma once
// Choosing the reference the joints follow: the paper's sine, the shipped gait profiles, or any CSV
// file through a column mapping (docs/profiles.md). The selection is previewed (one cycle per joint
// against the joint's angle limits, in degrees, with its velocity and acceleration peaks against the
// limits) and only "Use" hands it to the engine, through Engine::setReference (refused during a trial,
// with the engine's reason). A file that fails to load shows the loader's message with its file, line
// and column; the selection made before stays. The Stride box follows the mapping: a spec with its own
// stride= shows it and locks the box, a time file's spec shows that no stride applies. Enter in any of
// the file fields loads, as the Load button does. An excitation (chirp, multisine) shows its fields
// (ExcitationEditor: joint, band, amplitude, offset, sweep and fade or period); each edit is checked
// and previewed at once, a wrong set is said next to the fields and cannot be used, the other joint
// is held still, and the last good set is kept in QSettings (profile/excitation/...) for the next start.
//
// GUI thread only: the engine is touched through its front-end calls, never from another thread.
#include <QString>
#include <QWidget>
#include <array>
#include <memory>
#include <optional>

#include "common/joint.hpp"
#include "engine/engine.hpp"
#include "panels/excitation_editor.hpp"
#include "reference/excitation_reference.hpp"
#include "reference/reference.hpp"
#include "reference/sine_reference.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QwtPlot;

namespace rrf::gui {

class ProfilePanel : public QWidget {
  Q_OBJECT
 public:
  enum class BuiltIn {
    PaperSine,                     // 25 deg sin(2 pi 1.157 t) on the ankle (the paper's test)
    MeasuredAnkle,                 // Fukuchi et al. 2017, RBDS001, right ankle at 3.5 m/s
    SyntheticMtp,                  // the shipped SYNTHETIC MTP profile
    MeasuredAnkleAndSyntheticMtp,  // both, as one stride of the two joints
    ExcitationChirp,               // identification: a chirp as the Excitation fields say (default below)
    ExcitationMultisine,           // identification: a multisine as the Excitation fields say (default below)
  };
  // The excitations' defaults (reference/excitation_reference.hpp): chirp 0.2-3 Hz, 15 deg, 20 s sweeps,
  // 0.5 s fade; multisine 0.2-3 Hz, 15 deg, 10 s period; both about 0 deg on the ankle.
  static ChirpParams builtInChirp();
  static MultisineParams builtInMultisine();
  // The stride the shipped %-of-cycle profiles run at (the reference paper's cycle).
  static constexpr double kBuiltInStrideS = 0.864;

  // resources_dir: the folder holding profiles/ (the shipped gait profiles). Selects the paper's sine.
  ProfilePanel(Engine& engine, const QString& resources_dir, QWidget* parent = nullptr);

  // Select (and preview) a reference; nothing is sent to the engine. False with lastError() set when
  // it cannot be loaded; the previous selection stays. An excitation is selected with the fields as
  // they are, so that they can be corrected: false (lastError() the fields' problem) when they are wrong.
  bool selectBuiltIn(BuiltIn b);
  // The excitation fields (degrees, Hz, s at this edge); setting them checks, previews an excitation
  // that is selected and, when they are good, saves them.
  ExcitationSettings excitationSettings() const;
  void setExcitationSettings(const ExcitationSettings& s);
  // The fields' problem ("Amplitude: ..."), empty when they are good.
  QString excitationProblem() const;
  ExcitationEditor* excitationEditor() const { return excitation_; }
  // The QSettings group the excitation fields are kept in.
  static QString excitationSettingsGroup() { return QStringLiteral("profile/excitation"); }
  // stride_s > 0 is the stride of a %-of-cycle file whose spec gives none (a spec's own stride= must
  // not contradict it); a time file ignores it. 0 leaves the spec as it is. An empty spec reads the
  // native columns.
  bool loadFile(const QString& path, const QString& mapping_spec, double stride_s);
  // A profile in two files, as rrf-trial's --profile/--map and --mtp-profile/--mtp-map (a durability
  // protocol's "profile"): every joint of `path`, the MTP from mtp_path when it is given. Loaded as
  // loadFile loads one (the same messages, the selection kept on a failure); the hash of the pair is the
  // hash of the two files' hashes.
  bool loadFiles(const QString& path, const QString& mapping_spec, const QString& mtp_path,
                 const QString& mtp_mapping_spec, double stride_s);
  // Sends the selection to the engine for each joint it has. False with lastError() set on refusal.
  bool useSelected();

  QString lastError() const { return last_error_; }
  int previewCurveCount() const;
  bool hasSelection() const noexcept { return selection_.has_value(); }
  QString selectedDescription() const;
  // The selection's reference of a joint (nullptr when it has none).
  std::shared_ptr<const Reference> selectedReference(Joint j) const;
  // The velocity/acceleration peaks against the limits, as shown under the plot (plain text).
  QString peaksText() const;
  // What the panel last sent to the engine (empty before the first Use).
  QString inUseDescription() const { return in_use_; }
  // Its content hash for the trial record (trial/trial_metadata.hpp: of the profile file's bytes, or of
  // a built-in's definition text) and its cycle period (the longest of its joints'); empty / 0 before
  // the first Use.
  std::string inUseHash() const { return in_use_hash_; }
  double inUsePeriodS() const noexcept { return in_use_period_s_; }
  // The canonical definition text of a sine reference, for its content hash.
  static std::string sineDefinition(const SineParams& p);

  QwtPlot* previewPlot() const { return plot_; }
  QComboBox* sourceBox() const { return source_; }
  QLineEdit* pathEdit() const { return path_; }
  QLineEdit* mappingEdit() const { return mapping_; }
  QDoubleSpinBox* strideBox() const { return stride_; }
  QPushButton* useButton() const { return use_; }
  QLabel* statisticsLabel() const { return peaks_label_; }
  QLabel* errorLabel() const { return error_; }

  // The text with zero-width spaces in its long runs without blanks, so a word-wrapped label can break
  // them (what the panel's labels show; lastError() and the descriptions stay as they are).
  static QString wrappable(const QString& text);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 Q_SIGNALS:
  // After Use: the engine has accepted the reference described.
  void referenceChanged(const QString& description);
  // A new selection is previewed (not yet in the engine).
  void selectionChanged(const QString& description);
  void errorShown(const QString& message);

 private:
  struct JointSelection {
    std::shared_ptr<const Reference> reference;
    double period_s = 0.0;
  };
  struct Selection {
    QString description;
    std::string hash;  // profileHashOfFile / profileHashOfDefinition
    std::array<JointSelection, kJointCount> joints{};
    QString unusable;  // why Use must refuse it (an excitation's wrong fields); empty when it may be used
  };

  void buildUi();
  void select(Selection s, int source_index);
  void updatePreview();
  void showError(const QString& message);
  void clearError();
  void browse();
  void loadFromFields();
  void sourceActivated(int index);
  void syncStrideBox();
  std::optional<Selection> loadBuiltIn(BuiltIn b, QString& error) const;
  Selection excitationSelection() const;
  void excitationChanged();
  void updateExcitationItems();
  void saveExcitationSettings() const;
  void restoreExcitationSettings();
  bool excitationSelected() const;

  Engine& engine_;
  QString resources_dir_;
  std::optional<Selection> selection_;
  std::optional<Selection> csv_selection_;  // the last CSV file loaded, to switch back to it
  QString last_error_;
  QString in_use_;
  std::string in_use_hash_;
  double in_use_period_s_ = 0.0;
  double box_stride_s_ = kBuiltInStrideS;  // the operator's stride, shown when the mapping gives none
  QString peaks_;
  bool within_limits_ = true;

  QComboBox* source_ = nullptr;
  QLineEdit* path_ = nullptr;
  QLineEdit* mapping_ = nullptr;
  QDoubleSpinBox* stride_ = nullptr;
  QwtPlot* plot_ = nullptr;
  QLabel* description_ = nullptr;
  QLabel* peaks_label_ = nullptr;
  QLabel* error_ = nullptr;
  QLabel* in_use_label_ = nullptr;
  QPushButton* use_ = nullptr;
  ExcitationEditor* excitation_ = nullptr;
  QWidget* csv_box_ = nullptr;
};

}  // namespace rrf::gui
