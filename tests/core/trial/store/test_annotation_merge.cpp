// The three-way merge of a synced trial's notes and tags (annotation_merge.hpp), every case of the
// table in its header, and the digests it compares.
#include "trial/store/annotation_merge.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rrf {
namespace {

TEST(AnnotationMerge, EveryCaseOfTheThreeWayTable) {
  EXPECT_EQ(mergeAnnotation("x", "x", "x"), AnnotationMerge::InStep);
  EXPECT_EQ(mergeAnnotation("x", "y", "y"), AnnotationMerge::RecordAgreement);
  EXPECT_EQ(mergeAnnotation("", "y", "y"), AnnotationMerge::RecordAgreement);
  EXPECT_EQ(mergeAnnotation("x", "y", "x"), AnnotationMerge::PushWorkspace);
  EXPECT_EQ(mergeAnnotation("x", "x", "z"), AnnotationMerge::KeepLabStore);
  EXPECT_EQ(mergeAnnotation("x", "y", "z"), AnnotationMerge::Conflict);
  // Nothing remembered and the sides differ: there is no telling which one moved.
  EXPECT_EQ(mergeAnnotation("", "y", "z"), AnnotationMerge::Conflict);
}

TEST(AnnotationMerge, TagDigestsIgnoreOrderRepeatsAndGoldenButNotTheSplitOfTheText) {
  EXPECT_EQ(tagsDigest({"b", "a"}), tagsDigest({"a", "b", "a"}));
  EXPECT_EQ(tagsDigest({"a", "golden"}), tagsDigest({"a"}));
  EXPECT_EQ(tagsDigest({"golden"}), tagsDigest({}));
  EXPECT_NE(tagsDigest({"ab"}), tagsDigest({"a", "b"}));
  EXPECT_NE(tagsDigest({"a"}), tagsDigest({}));
  EXPECT_NE(tagsDigest({""}), tagsDigest({}));
  EXPECT_EQ(tagsDigest({}).size(), 64u);
  // The SHA-256 of the empty message: notes "" are a value like any other.
  EXPECT_EQ(notesDigest(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_NE(notesDigest("a"), notesDigest("a "));
}

}  // namespace
}  // namespace rrf
