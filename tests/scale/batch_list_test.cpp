// Scene lists, names and shards of `adf batch`; the matcher choice and scene classification of
// `adf pose` (src/app/batch_list.cpp and pose_photos.cpp).
#include <gtest/gtest.h>

#include <fstream>

#include "adf/app/batch_list.h"
#include "adf/app/pose_photos.h"
#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf::app {
namespace {

namespace fs = std::filesystem;

TEST(BatchList, NamesSkipTheInsideOfACapture) {
  EXPECT_EQ(scene_name_from_path("captures/fox/images"), "fox");
  EXPECT_EQ(scene_name_from_path("captures/fox/images/"), "fox");
  EXPECT_EQ(scene_name_from_path("/data/room/sparse/0"), "room");
  EXPECT_EQ(scene_name_from_path("/data/lego/transforms_train.json"), "lego");
  EXPECT_EQ(scene_name_from_path("my scene (2)"), "my_scene__2_");
}

TEST(BatchList, DuplicateNamesAreDisambiguatedInListOrder) {
  std::vector<BatchScene> scenes = {{0, "a/fox", {}}, {1, "b/fox/images", {}}, {2, "b/fox", {}}, {3, "room", {}}};
  assign_scene_names(scenes);
  EXPECT_EQ(scenes[0].name, "fox");
  EXPECT_EQ(scenes[1].name, "b-fox");
  EXPECT_EQ(scenes[2].name, "b-fox-2");
  EXPECT_EQ(scenes[3].name, "room");
}

TEST(BatchList, ListFileSkipsCommentsAndResolvesRelativePaths) {
  const fs::path dir = test::temp_dir("batch_list_file");
  std::ofstream(dir / "scenes.txt") << "# captures\n\n  one  \n/abs/two\n   # indented comment\nsub/three/images\n";
  const std::vector<BatchScene> scenes = read_scene_list(dir / "scenes.txt");
  ASSERT_EQ(scenes.size(), 3u);
  EXPECT_EQ(scenes[0].path, (dir / "one").lexically_normal());
  EXPECT_EQ(scenes[1].path, fs::path("/abs/two"));
  EXPECT_EQ(scenes[2].name, "three");
  EXPECT_EQ(scenes[2].index, 2);
}

TEST(BatchList, FolderListsItsSubfoldersSorted) {
  const fs::path dir = test::temp_dir("batch_list_folder");
  for (const char* name : {"b", "a", ".hidden"}) fs::create_directories(dir / name);
  std::ofstream(dir / "not_a_scene.txt") << "x\n";
  const std::vector<BatchScene> scenes = read_scene_list(dir);
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[0].name, "a");
  EXPECT_EQ(scenes[1].name, "b");
}

TEST(BatchList, EmptyOrMissingListIsAnInputError) {
  const fs::path dir = test::temp_dir("batch_list_empty");
  std::ofstream(dir / "empty.txt") << "# nothing\n\n";
  EXPECT_THROW(read_scene_list(dir / "empty.txt"), InputError);
  EXPECT_THROW(read_scene_list(dir / "missing.txt"), InputError);
}

TEST(BatchList, ShardsPartitionTheIndices) {
  const Shard s = Shard::parse("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  for (int i = 0; i < 30; ++i) {
    int owners = 0;
    for (int k = 0; k < 3; ++k) owners += Shard{k, 3}.owns(i) ? 1 : 0;
    EXPECT_EQ(owners, 1) << "scene " << i;
  }
  EXPECT_TRUE(s.owns(5));
  EXPECT_FALSE(s.owns(6));
  for (const char* bad : {"3/3", "-1/2", "1", "a/2", "0/0", "1/2x", ""}) EXPECT_THROW(Shard::parse(bad), InputError) << bad;
}

TEST(PosePhotos, SequenceNamesAndMatcherChoice) {
  std::vector<std::string> frames, photos;
  for (int i = 1; i <= 40; ++i) {
    frames.push_back("frame_" + std::to_string(1000 + i) + ".jpg");
    photos.push_back("IMG_" + std::to_string(i) + (i % 2 ? "a" : "b") + ".jpg");
  }
  EXPECT_TRUE(names_form_sequence(frames));
  EXPECT_FALSE(names_form_sequence(photos));
  EXPECT_FALSE(names_form_sequence({"a_1.jpg", "b_2.jpg"}));
  EXPECT_FALSE(names_form_sequence({"1.jpg", "1.png"}));  // the same frame number twice
  EXPECT_EQ(choose_matcher(Matcher::Auto, frames).matcher, Matcher::Sequential);
  EXPECT_EQ(choose_matcher(Matcher::Auto, photos).matcher, Matcher::Exhaustive);
  const std::vector<std::string> few(frames.begin(), frames.begin() + 12);
  EXPECT_EQ(choose_matcher(Matcher::Auto, few).matcher, Matcher::Exhaustive);
  EXPECT_EQ(choose_matcher(Matcher::Sequential, few).matcher, Matcher::Sequential);
  // Many unordered photos: the vocabulary tree (exhaustive matching grows as n^2).
  std::vector<std::string> many;
  for (int i = 0; i < kVocabTreeMinPhotos; ++i) many.push_back("IMG_" + std::to_string(i) + "x.jpg");
  EXPECT_EQ(choose_matcher(Matcher::Auto, many).matcher, Matcher::VocabTree);
  many.pop_back();
  EXPECT_EQ(choose_matcher(Matcher::Auto, many).matcher, Matcher::Exhaustive);
  EXPECT_EQ(choose_matcher(Matcher::VocabTree, few).matcher, Matcher::VocabTree);
  EXPECT_STREQ(matcher_name(Matcher::VocabTree), "vocab-tree");
}

TEST(PosePhotos, ScenesWithAndWithoutPoses) {
  const fs::path dir = test::temp_dir("pose_photos_classify");
  fs::create_directories(dir / "capture" / "images");
  std::ofstream(dir / "capture" / "images" / "0001.JPG") << "x";
  std::ofstream(dir / "capture" / "images" / "notes.txt") << "x";
  EXPECT_FALSE(has_poses(dir / "capture"));
  EXPECT_EQ(photo_folder(dir / "capture"), dir / "capture" / "images");
  EXPECT_EQ(list_photos(dir / "capture" / "images").size(), 1u);
  fs::create_directories(dir / "capture" / "sparse" / "0");
  std::ofstream(dir / "capture" / "sparse" / "0" / "cameras.txt") << "";
  std::ofstream(dir / "capture" / "sparse" / "0" / "images.txt") << "";
  EXPECT_TRUE(has_poses(dir / "capture"));
  fs::create_directories(dir / "synth");
  std::ofstream(dir / "synth" / "transforms.json") << "{}";
  EXPECT_TRUE(has_poses(dir / "synth"));
  EXPECT_TRUE(has_poses(dir / "synth" / "transforms.json"));
  EXPECT_FALSE(photo_folder(dir / "synth").has_value());
  EXPECT_FALSE(has_poses(dir / "missing"));
}

}  // namespace
}  // namespace adf::app
