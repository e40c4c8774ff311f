#include "trial/store/annotation_merge.hpp"

#include <array>
#include <cstdint>
#include <set>

#include "trial/store/sha256.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {

std::string notesDigest(std::string_view notes) { return sha256Hex(notes); }

std::string tagsDigest(const std::vector<std::string>& tags) {
  std::set<std::string_view> sorted;
  for (const std::string& t : tags)
    if (t != kGoldenTag) sorted.insert(t);
  Sha256 h;
  for (std::string_view t : sorted) {
    std::array<std::uint8_t, 8> length{};
    auto n = static_cast<std::uint64_t>(t.size());
    for (std::uint8_t& b : length) {
      b = static_cast<std::uint8_t>(n & 0xffu);
      n >>= 8;
    }
    h.update(length);
    h.update(t);
  }
  return toHex(h.finish());
}

AnnotationMerge mergeAnnotation(std::string_view agreed, std::string_view workspace,
                                std::string_view lab_store) noexcept {
  if (workspace == lab_store) return workspace == agreed ? AnnotationMerge::InStep : AnnotationMerge::RecordAgreement;
  if (agreed.empty()) return AnnotationMerge::Conflict;
  if (lab_store == agreed) return AnnotationMerge::PushWorkspace;
  if (workspace == agreed) return AnnotationMerge::KeepLabStore;
  return AnnotationMerge::Conflict;
}

}  // namespace rrf
