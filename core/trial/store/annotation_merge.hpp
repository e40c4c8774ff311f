#pragma once
// Keeping a trial's notes and tags in step between the workspace that recorded it and its copy in a
// lab store, after the recording itself was synced.
//
// Both sides may edit them: the operator at the rig (in the workspace) and, in the lab store, the
// operator who pushed the trial or an admin. The sync remembers, per trial, a digest of the notes and
// one of the tags as both sides held them when they last agreed (SyncMark::notes_sha256 and
// tags_sha256). Each field is then merged three ways on its own:
//   workspace == lab store             in step (the remembered digest is updated when it differs)
//   only the workspace changed         the workspace's value is pushed to the lab store
//   only the lab store changed         left as it is: the lab store's edit is not taken back into
//                                      the workspace (a rig's file stays what its operators wrote)
//   both changed, to different values  a conflict: neither is overwritten, the sync reports it
// Notes and tags are separate fields so that an update cut off between the two (a lost connection)
// is finished by the next sync rather than seen as a conflict.
//
// The tags' digest leaves out 'golden': a workspace's golden trial is its own baseline, and in a lab
// store only analysts set the baseline, so neither side's 'golden' is ever pushed or overwritten.
#include <string>
#include <string_view>
#include <vector>

namespace rrf {

// SHA-256 of the notes' bytes (64 hex digits).
std::string notesDigest(std::string_view notes);
// SHA-256 over the tags other than 'golden', sorted and without repeats, each as its byte length
// (8 bytes, little-endian) then its bytes, so no two tag lists share a digest by concatenation.
std::string tagsDigest(const std::vector<std::string>& tags);

enum class AnnotationMerge {
  InStep,           // equal on both sides, as remembered
  RecordAgreement,  // equal on both sides, not as remembered: remember the new value
  PushWorkspace,    // only the workspace changed it
  KeepLabStore,     // only the lab store changed it
  Conflict,         // both changed it, to different values
};

// The three-way decision for one field from its digests. An empty `agreed` (nothing remembered)
// with differing sides is a conflict: there is no telling which side moved.
AnnotationMerge mergeAnnotation(std::string_view agreed, std::string_view workspace,
                                std::string_view lab_store) noexcept;

}  // namespace rrf
