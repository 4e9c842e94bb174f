// `adf pose` end to end: COLMAP registers views of a synth scene into a scene `adf train`
// reads (skipped where colmap is not installed), and the one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "adf/app/pose_job.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "adf_process.h"

namespace adf::test {
namespace {

namespace fs = std::filesystem;

bool colmap_on_path() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / "colmap").c_str(), X_OK) == 0) return true;
  return false;
}

void write_photo(const fs::path& path) {
  Image8 image(32, 24);
  for (std::size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = static_cast<std::uint8_t>((i * 37) % 251);
  write_png(path, image);
}

// --first-octave auto: native size from 800 pixels on the longest side after --max-image-size, 2x
// upsampling below; an explicit octave is kept.
TEST(PoseJob, FirstOctaveAutoUpsamplesOnlySmallPhotos) {
  app::PoseJob job;
  EXPECT_EQ(job.first_octave, app::kFirstOctaveAuto);
  EXPECT_EQ(job.first_octave_for(1920), 0);  // resized to the default --max-image-size 800
  EXPECT_EQ(job.first_octave_for(800), 0);
  EXPECT_EQ(job.first_octave_for(799), -1);
  EXPECT_EQ(job.first_octave_for(200), -1);
  job.max_image_size = 640;
  EXPECT_EQ(job.first_octave_for(1920), -1);
  job.max_image_size = 0;
  EXPECT_EQ(job.first_octave_for(1920), 0);
  job.first_octave = -1;
  EXPECT_EQ(job.first_octave_for(1920), -1);
  job.photos = "photos", job.out = "scene";
  EXPECT_NO_THROW(job.check());
  job.first_octave = -3;
  EXPECT_THROW(job.check(), InputError);
}

TEST(PoseCli, WithoutColmapOnPathIsAOneLineError) {
  const fs::path dir = temp_dir("pose_no_colmap");
  fs::create_directories(dir / "photos");
  write_photo(dir / "photos" / "0001.png");
  const AdfResult r = run_adf({"pose", (dir / "photos").string(), "--out", (dir / "scene").string()}, dir / "log.txt",
                              std::string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("adf: error: adf pose: colmap: COLMAP is not installed"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(PoseCli, AFolderWithoutPhotosIsAnError) {
  const fs::path dir = temp_dir("pose_empty");
  fs::create_directories(dir / "photos");
  std::ofstream(dir / "photos" / "readme.txt") << "no photos here\n";
  AdfResult r = run_adf({"pose", (dir / "photos").string(), "--out", (dir / "scene").string()}, dir / "log.txt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("PHOTOS: expected photos"), std::string::npos) << r.output;
  r = run_adf({"pose", (dir / "missing").string(), "--out", (dir / "scene").string()}, dir / "log2.txt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("found no such folder"), std::string::npos) << r.output;
}

// DIR/photos: 12 consecutive views of a 36-view orbit of a synth scene at 200x150 (10 degrees
// apart, each sees its neighbours), view i named name_of(i).
template <typename NameOf>
void synth_photos(const fs::path& dir, NameOf name_of) {
  const AdfResult r = run_adf({"synth", (dir / "synth").string(), "--views", "36", "--width", "200", "--height",
                               "150", "--samples", "2", "--seed", "1"},
                              dir / "synth.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  fs::create_directories(dir / "photos");
  for (int i = 0; i < 12; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", i);
    fs::copy_file(dir / "synth" / "images" / name, dir / "photos" / name_of(i));
  }
}

TEST(PoseCli, VocabTreeMatcherRegistersUnorderedPhotos) {
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not installed (tools/install-deps installs it): skipped";
  const fs::path dir = temp_dir("pose_vocab_tree");
  // Names that are no numbered sequence, in an order that is not the orbit's. Each photo is
  // matched with the 11 others the tree ranks first, all of them: this checks the steps, not the
  // retrieval (12 weakly textured views register 6-12 even exhaustively matched, so fewer
  // candidates make the count a matter of luck; docs/benchmarks.md "Pose" measures the retrieval
  // on 250 photos).
  ASSERT_NO_FATAL_FAILURE(synth_photos(dir, [](int i) { return "view_" + std::string(1, static_cast<char>('a' + (7 * i) % 12)) + ".png"; }));
  const AdfResult r = run_adf({"pose", (dir / "photos").string(), "--out", (dir / "scene").string(), "--matcher",
                               "vocab-tree", "--vocab-tree-images", "11", "--min-inliers", "15", "--threads", "2"},
                              dir / "pose.log");
  ASSERT_EQ(r.exit_code, 0) << r.output << file_text(dir / "scene" / "colmap.log").substr(0, 4000);
  EXPECT_NE(r.output.find("vocab-tree matching (as requested): the vocabulary tree"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("vocab_tree_builder done in"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("vocab_tree_matcher done in"), std::string::npos) << r.output;
  const nlohmann::json pose = nlohmann::json::parse(file_text(dir / "scene" / "pose.json"));
  EXPECT_EQ(pose["matcher"], "vocab-tree");
  EXPECT_EQ(pose["options"]["vocab_tree_images"], 11);
  EXPECT_GE(pose["registered"].get<int>(), 6) << pose.dump(2);  // as RegistersSynthViewsIntoATrainableScene
  EXPECT_FALSE(fs::exists(dir / "scene" / "colmap-work"));
}

TEST(PoseCli, RegistersSynthViewsIntoATrainableScene) {
  if (!colmap_on_path()) GTEST_SKIP() << "colmap is not installed (tools/install-deps installs it): skipped";
  const fs::path dir = temp_dir("pose_synth");
  ASSERT_NO_FATAL_FAILURE(synth_photos(dir, [](int i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", i);
    return std::string(name);
  }));
  AdfResult r;
  // --min-inliers 15: the synth textures give only ~300 SIFT features a view at 200x150.
  r = run_adf({"pose", (dir / "photos").string(), "--out", (dir / "scene").string(), "--matcher", "auto",
               "--min-inliers", "15", "--threads", "2"},
              dir / "pose.log");
  ASSERT_EQ(r.exit_code, 0) << r.output << file_text(dir / "scene" / "colmap.log").substr(0, 4000);
  EXPECT_NE(r.output.find("exhaustive matching (auto: a small set"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[3/3] mapper done in"), std::string::npos) << r.output;
  const nlohmann::json pose = nlohmann::json::parse(file_text(dir / "scene" / "pose.json"));
  EXPECT_EQ(pose["photos"], 12);
  // 6 = the default --min-registered 0.5: on these weakly textured views COLMAP registers
  // between 6 and 12 from run to run (multi-threaded RANSAC); below 6 adf pose must fail.
  const int registered = pose["registered"].get<int>();
  EXPECT_GE(registered, 6) << pose.dump(2);
  EXPECT_EQ(pose["unregistered"].size(), static_cast<std::size_t>(12 - registered));
  if (registered < 12) {
    EXPECT_NE(r.output.find("warning: " + std::to_string(registered) + " of 12 photos registered"), std::string::npos)
        << r.output;
  }
  EXPECT_TRUE(fs::exists(dir / "scene" / "sparse" / "0" / "images.bin"));
  EXPECT_TRUE(fs::exists(dir / "scene" / "images" / "0000.png"));
  EXPECT_FALSE(fs::exists(dir / "scene" / "colmap-work"));

  r = run_adf({"train", (dir / "scene").string(), "--out", (dir / "model").string(), "--steps", "20",
               "--batch-samples", "8192"},
              dir / "train.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "model" / "model.adf"));

  // Posing into a scene that already has a model is refused rather than overwritten.
  r = run_adf({"pose", (dir / "photos").string(), "--out", (dir / "scene").string()}, dir / "pose-again.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("already holds a COLMAP model"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace adf::test
