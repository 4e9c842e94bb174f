// audit_dataset end to end on datasets written to disk, its outputs, and bad input.
#include "adf/audit/dataset_audit.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "adf/core/error.h"
#include "audit/audit_test_dataset.h"
#include "support/test_support.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;

struct Fixture {
  fs::path dataset, scene;
};

Fixture make_fixture(const std::string& name, int pairs = 2, int format_version = 1) {
  const fs::path root = test::temp_dir(name);
  Fixture f{root / "dataset", root / "scene"};
  test::write_test_dataset(
      f.dataset, std::vector<test::TestLabels>(static_cast<std::size_t>(pairs), test::exact_labels()), {},
      format_version);
  test::write_test_scene(f.scene);
  return f;
}

std::string input_error(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(DatasetAudit, ExactDatasetOnDiskHasNoLabelErrorAndWritesJsonAndMarkdown) {
  const Fixture f = make_fixture("exact");
  const DatasetAudit a = audit_dataset(f.dataset, f.scene);
  ASSERT_EQ(a.pairs.size(), 2u);
  EXPECT_EQ(a.truth_mesh, f.scene / "mesh.ply");
  const LabelMetrics m = label_metrics(a.overall.dataset);
  EXPECT_GT(m.valid_pixels, 0u);
  EXPECT_LT(m.epe_px, 1e-3);  // 1e-3 px: float32 .flo storage and float32 ray-cast depth
  EXPECT_DOUBLE_EQ(m.bad_percent, 0.0);
  EXPECT_DOUBLE_EQ(m.coverage_percent, 100.0);
  EXPECT_EQ(a.overall.dataset.valid, 2 * a.pairs[0].audit.dataset.valid) << "overall pools both pairs";

  const nlohmann::json j = nlohmann::json::parse(audit_json(a));
  EXPECT_EQ(j["kind"], "audit");
  EXPECT_EQ(j["pairs"].size(), 2u);
  EXPECT_EQ(j["pairs"][0]["id"], "000000");
  EXPECT_EQ(j["overall"]["ablation"].size(), static_cast<std::size_t>(kNumAblationRows));
  EXPECT_EQ(j["overall"]["masks"].size(), static_cast<std::size_t>(kNumDetectors));
  EXPECT_TRUE(j["overall"]["masks"][1]["precision"].is_null()) << "M_ssim rejects nothing: no precision";
  EXPECT_DOUBLE_EQ(j["overall"]["masks"][0]["recall"].get<double>(), 1.0);

  const std::string table = format_audit_table(a);
  EXPECT_NE(table.find("all (pixel-weighted)"), std::string::npos);
  EXPECT_NE(table.find("all but M_dc"), std::string::npos);
  const std::string md = audit_markdown(a);
  EXPECT_NE(md.find("| all masks |"), std::string::npos);
  EXPECT_NE(md.find("---:|"), std::string::npos);
}

// Format 1 and 2 keep every mask in masks/<id>.exr, format 3 has one file a mask: the same
// labels give the same tables (M_mb, absent in format 1, is 0 in the others: it rejects nothing).
TEST(DatasetAudit, EveryFormatVersionGivesTheSameAudit) {
  // Every figure of the audit, without the paths (each fixture has its own folder).
  const auto figures = [](const Fixture& f) {
    nlohmann::json j = nlohmann::json::parse(audit_json(audit_dataset(f.dataset, f.scene)));
    j.erase("dataset"), j.erase("truth_mesh");
    return j;
  };
  const nlohmann::json expected = figures(make_fixture("format1", 2, 1));
  EXPECT_GT(expected["overall"]["valid_pixels"].get<int>(), 0);
  for (int version : {2, 3}) {
    const Fixture f = make_fixture("format" + std::to_string(version), 2, version);
    EXPECT_EQ(figures(f), expected) << "format " << version;
    const DatasetAudit a = audit_dataset(f.dataset, f.scene);
    EXPECT_EQ(a.overall.stored_valid_mismatches, 0u) << "format " << version;
  }
  EXPECT_TRUE(fs::exists(make_fixture("format3_files", 1, 3).dataset / "masks" / "000000_M_mb.exr"));
}

TEST(DatasetAudit, MissingMaskFileOrNewerFormatIsAnInputErrorNamingIt) {
  const Fixture f = make_fixture("missing_mask", 1, 3);
  fs::remove(f.dataset / "masks" / "000000_M_conf.exr");
  std::string msg = input_error([&] { audit_dataset(f.dataset, f.scene); });
  EXPECT_NE(msg.find("000000_M_conf.exr"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pairs[0].files.masks.M_conf"), std::string::npos) << msg;

  const Fixture g = make_fixture("newer_format", 1, 3);
  nlohmann::json m = nlohmann::json::parse(read_text_file(g.dataset / "manifest.json"));
  m["format"]["version"] = 99;
  write_text_atomically(g.dataset / "manifest.json", m.dump());
  msg = input_error([&] { audit_dataset(g.dataset, g.scene); });
  EXPECT_NE(msg.find("manifest.json: format.version: expected 1..3"), std::string::npos) << msg;
}

TEST(DatasetAudit, TruthMayBeAMeshFile) {
  const Fixture f = make_fixture("mesh_file", 1);
  const DatasetAudit a = audit_dataset(f.dataset, f.scene / "mesh.ply");
  EXPECT_EQ(a.mesh_triangles, 4u);
}

TEST(DatasetAudit, MissingManifestIsAnInputErrorNamingIt) {
  const fs::path dir = test::temp_dir("empty");
  const std::string msg = input_error([&] { audit_dataset(dir, dir); });
  EXPECT_NE(msg.find("manifest.json"), std::string::npos) << msg;
}

TEST(DatasetAudit, MissingPairFileIsAnInputErrorNamingIt) {
  const Fixture f = make_fixture("missing_flo", 1);
  fs::remove(f.dataset / "flow" / "000000.flo");
  const std::string msg = input_error([&] { audit_dataset(f.dataset, f.scene); });
  EXPECT_NE(msg.find("000000.flo"), std::string::npos) << msg;
}

TEST(DatasetAudit, MissingMeshIsAnInputErrorNamingIt) {
  const Fixture f = make_fixture("missing_mesh", 1);
  fs::remove(f.scene / "mesh.ply");
  std::string msg = input_error([&] { audit_dataset(f.dataset, f.scene); });
  EXPECT_NE(msg.find("mesh.ply"), std::string::npos) << msg;
  msg = input_error([&] { audit_dataset(f.dataset, f.scene / "nothing.obj"); });
  EXPECT_NE(msg.find("nothing.obj"), std::string::npos) << msg;
}

TEST(DatasetAudit, SizeMismatchIsAnInputErrorNamingTheFile) {
  const Fixture f = make_fixture("size", 1);
  bake::write_flow_flo(f.dataset / "flow" / "000000.flo", bake::FlowField(32, 24, false));
  const std::string msg = input_error([&] { audit_dataset(f.dataset, f.scene); });
  EXPECT_NE(msg.find("000000.flo"), std::string::npos) << msg;
  EXPECT_NE(msg.find("32x24"), std::string::npos) << msg;
}

TEST(DatasetAudit, MalformedPoseIsAnInputErrorNamingTheField) {
  const Fixture f = make_fixture("pose", 1);
  nlohmann::json m = nlohmann::json::parse(read_text_file(f.dataset / "manifest.json"));
  m["pairs"][0]["cam_from_world_j"] = {{1, 0, 0}, {0, 1, 0}};
  write_text_atomically(f.dataset / "manifest.json", m.dump());
  const std::string msg = input_error([&] { audit_dataset(f.dataset, f.scene); });
  EXPECT_NE(msg.find("pairs[0].cam_from_world_j"), std::string::npos) << msg;
}

}  // namespace
}  // namespace adf::audit
