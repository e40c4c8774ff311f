#include "trials/identification_results.hpp"

#include <QFile>
#include <QFileInfo>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "twin/twin_params_file.hpp"

namespace rrf::gui {

IdentificationResults::IdentificationResults(QObject* parent) : QObject(parent) {}

IdentificationResults::~IdentificationResults() = default;

QString resultTitle(const IdentificationResult& result) {
  QStringList trials;
  for (const TrialProvenance& t : result.fitted) trials << QStringLiteral("#%1").arg(t.trial_id);
  QStringList joints;
  for (const JointIdentification& j : result.joints) {
    const std::string_view n = jointName(j.fit.joint);
    joints << QString::fromUtf8(n.data(), static_cast<int>(n.size()));
  }
  QString t = trials.join(QLatin1Char(' '));
  if (!joints.isEmpty()) t += QStringLiteral(", ") + joints.join(QStringLiteral(" + "));
  if (result.cancelled) t += QObject::tr(" (cancelled)");
  return t;
}

ParameterColumn parameterColumnOf(const IdentificationResult& result, const QString& title) {
  ParameterColumn c;
  c.title = title;
  for (const JointIdentification& j : result.joints) c.joints.emplace_back(j.fit.joint, j.fit.params);
  return c;
}

std::size_t IdentificationResults::addResult(std::shared_ptr<const IdentificationResult> result, const QString& title) {
  IdentificationEntry e;
  e.title = title.isEmpty() ? resultTitle(*result) : title;
  e.twin = result->identified;
  e.column = parameterColumnOf(*result, e.title);
  e.result = std::move(result);
  entries_.push_back(std::move(e));
  Q_EMIT changed();
  return entries_.size() - 1;
}

std::optional<QString> IdentificationResults::addFile(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return tr("could not read '%1': %2").arg(path, f.errorString());
  const QByteArray bytes = f.readAll();
  return addJson(bytes.toStdString(), QFileInfo(path).fileName(), path.toStdString());
}

std::optional<QString> IdentificationResults::addJson(const std::string& json_text, const QString& title,
                                                      const std::string& source) {
  IdentificationEntry e;
  e.title = title;
  try {
    e.twin = parseTwinParams(json_text, source);
    e.column = parameterColumnOfTwinJson(json_text, title, source);
  } catch (const std::exception& ex) {
    return QString::fromStdString(ex.what());
  }
  entries_.push_back(std::move(e));
  Q_EMIT changed();
  return std::nullopt;
}

void IdentificationResults::clear() {
  entries_.clear();
  Q_EMIT changed();
}

void IdentificationResults::remove(std::size_t index) {
  if (index >= entries_.size()) return;
  entries_.erase(entries_.begin() + static_cast<std::ptrdiff_t>(index));
  Q_EMIT changed();
}

std::vector<ParameterColumn> IdentificationResults::columns() const {
  std::vector<ParameterColumn> c;
  c.reserve(entries_.size());
  for (const IdentificationEntry& e : entries_) c.push_back(e.column);
  return c;
}

// ------------------------------------------------------------------------------- the file's provenance

namespace {

using json = nlohmann::json;

std::optional<ParameterStatus> statusOf(const std::string& s) {
  for (ParameterStatus st : {ParameterStatus::Identified, ParameterStatus::PoorlyDetermined, ParameterStatus::Fixed})
    if (parameterStatusName(st) == s) return st;
  return std::nullopt;
}

double numberOr(const json& j, const char* key, double fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

std::string textOr(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

IdentifiedParameter parameterOf(const json& e, const std::string& where) {
  if (!e.is_object()) throw std::runtime_error(where + ": an estimate is not an object");
  IdentifiedParameter p;
  p.key = textOr(e, "key");
  if (p.key.empty()) throw std::runtime_error(where + ": an estimate has no key");
  p.unit = textOr(e, "unit");
  const auto v = e.find("value");
  if (v == e.end() || !v->is_number()) throw std::runtime_error(where + ": " + p.key + " has no value");
  p.value = v->get<double>();
  p.prior = numberOr(e, "prior", p.value);
  p.std_error = numberOr(e, "std_error", 0.0);
  const auto st = statusOf(textOr(e, "status"));
  p.status = st.value_or(p.std_error > 0.0 ? ParameterStatus::Identified : ParameterStatus::Fixed);
  p.note = textOr(e, "note");
  return p;
}

}  // namespace

ParameterColumn parameterColumnOfTwinJson(const std::string& json_text, const QString& title,
                                          const std::string& source) {
  const json j = json::parse(json_text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::runtime_error(source + ": not a JSON object");
  const auto prov = j.find("provenance");
  if (prov == j.end() || !prov->is_object())
    throw std::runtime_error(source +
                             ": no \"provenance\" object: not an identified twin (rrf-trial identify --out, "
                             "or Save identified twin... in the workbench)");
  ParameterColumn c;
  c.title = title;
  const auto joints = prov->find("joints");
  if (joints == prov->end() || !joints->is_object())
    throw std::runtime_error(source + ": the provenance holds no estimates (\"joints\")");
  for (Joint jt : kAllJoints) {
    const auto it = joints->find(std::string(jointName(jt)));
    if (it == joints->end()) continue;
    const std::string where = source + ": provenance " + std::string(jointName(jt));
    if (!it->is_object()) throw std::runtime_error(where + ": not an object");
    // identifiedTwinJson: "parameters": {key: {value, prior, unit, status, std_error (when estimated), note}}.
    const auto list = it->find("parameters");
    if (list == it->end() || !list->is_object()) throw std::runtime_error(where + ": no \"parameters\" object");
    std::vector<IdentifiedParameter> params;
    for (auto e = list->begin(); e != list->end(); ++e) {
      json entry = *e;
      if (entry.is_object() && !entry.contains("key")) entry["key"] = e.key();
      params.push_back(parameterOf(entry, where));
    }
    // In fitCandidates() order, as a fit gives them (a JSON object's keys come back sorted).
    const auto rank = [](const std::string& key) {
      const auto& all = fitCandidates();
      for (std::size_t i = 0; i < all.size(); ++i)
        if (key == all[i].spec.key) return i;
      return all.size();
    };
    std::stable_sort(params.begin(), params.end(), [&](const IdentifiedParameter& a, const IdentifiedParameter& b) {
      return rank(a.key) < rank(b.key);
    });
    c.joints.emplace_back(jt, std::move(params));
  }
  if (c.joints.empty()) throw std::runtime_error(source + ": the provenance names no joint");
  return c;
}

}  // namespace rrf::gui
