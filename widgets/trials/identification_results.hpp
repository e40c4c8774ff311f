#pragma once
// The identification results of this session, in the order they were made or loaded: each fit the
// Identify dialog ran, and each identified-twin file the operator loaded to compare with. The Identify
// dialog's side-by-side parameter table shows one column per entry (the first is the one every other
// is compared with); the hysteresis view offers each entry's twin as the model it draws.
//
// GUI thread only.
#include <QObject>
#include <QString>
#include <memory>
#include <vector>

#include "identify/trial_identification.hpp"

namespace rrf::gui {

// One parameter column: per fitted joint, its parameters in fitCandidates() order.
struct ParameterColumn {
  QString title;
  std::vector<std::pair<Joint, std::vector<IdentifiedParameter>>> joints;
};

struct IdentificationEntry {
  QString title;                                       // "#3 #4 ankle (14:05:09)" or the file's name
  std::shared_ptr<const IdentificationResult> result;  // null for an entry loaded from a file
  RigTwinParams twin;                                  // the identified twin
  ParameterColumn column;
};

class IdentificationResults : public QObject {
  Q_OBJECT
 public:
  explicit IdentificationResults(QObject* parent = nullptr);
  ~IdentificationResults() override;

  // Adds a fit's result (titled after its trials and joints); returns its index.
  std::size_t addResult(std::shared_ptr<const IdentificationResult> result, const QString& title = {});
  // Adds an identified-twin file (identifiedTwinJson's format; its "provenance" holds the estimates).
  // Returns the error naming the file, or nothing.
  std::optional<QString> addFile(const QString& path);
  // Adds the text of such a file under the title (for a file already read).
  std::optional<QString> addJson(const std::string& json_text, const QString& title, const std::string& source);
  void clear();
  void remove(std::size_t index);

  const std::vector<IdentificationEntry>& entries() const noexcept { return entries_; }
  std::size_t size() const noexcept { return entries_.size(); }
  std::vector<ParameterColumn> columns() const;

 Q_SIGNALS:
  void changed();

 private:
  std::vector<IdentificationEntry> entries_;
};

// The column of a fit: every fitted joint's parameters as the fit gives them.
ParameterColumn parameterColumnOf(const IdentificationResult& result, const QString& title);
// The column of an identified-twin file's text: the estimates of its "provenance" with their standard
// errors and status. Throws std::runtime_error naming `source` when the text has none.
ParameterColumn parameterColumnOfTwinJson(const std::string& json_text, const QString& title,
                                          const std::string& source);
// "#3 #4, ankle + mtp" - the trials and joints of a result.
QString resultTitle(const IdentificationResult& result);

}  // namespace rrf::gui
