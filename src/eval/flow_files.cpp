#include "adf/eval/flow_files.h"

#include <algorithm>
#include <cctype>
#include <system_error>

#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/core/error.h"

namespace adf::eval {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// "a, b, c and 4 more (7 in all)"
std::string name_list(const std::vector<std::string>& names) {
  constexpr std::size_t kShown = 5;
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < kShown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > kShown)
    out += " and " + std::to_string(names.size() - kShown) + " more (" + std::to_string(names.size()) + " in all)";
  return out;
}

// "flow files (.png, .flo, .pfm)"
std::string kind_files(LabelKind kind) {
  return kind == LabelKind::kFlow ? "flow files (.png, .flo, .pfm)" : "disparity files (.png, .pfm)";
}

}  // namespace

bool is_flow_file(const std::filesystem::path& path, LabelKind kind) {
  const std::string ext = lower_extension(path);
  return ext == ".png" || ext == ".pfm" || (kind == LabelKind::kFlow && ext == ".flo");
}

bake::FlowField read_flow_file(const std::filesystem::path& path, LabelKind kind) {
  const std::string ext = lower_extension(path);
  if (kind == LabelKind::kDisparity) {
    if (ext == ".png") return bake::disparity_flow(bake::read_disparity_kitti_png(path), 1.0f);
    if (ext == ".pfm") return bake::disparity_flow(bake::read_disparity_pfm(path), 1.0f);
    throw_input_error(path.string(), "extension", "expected a disparity file (.png KITTI or .pfm)");
  }
  if (ext == ".png") return bake::read_flow_kitti_png(path);
  if (ext == ".flo") return bake::read_flow_flo(path);
  if (ext == ".pfm") return bake::read_flow_pfm(path);
  throw_input_error(path.string(), "extension", "expected a flow file (.png KITTI, .flo or .pfm)");
}

std::map<std::string, std::filesystem::path> list_flow_files(const std::filesystem::path& dir, LabelKind kind) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw_input_error(dir.string(), "folder", "expected a folder of " + kind_files(kind));
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && is_flow_file(entry.path(), kind)) paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  std::map<std::string, std::filesystem::path> files;
  for (const auto& p : paths) {
    const std::string key = p.stem().string();
    const auto [it, inserted] = files.emplace(key, p);
    if (!inserted)
      throw_input_error(dir.string(), key,
                        "two " + std::string(kind == LabelKind::kFlow ? "flow" : "disparity") +
                            " files share this name: " + it->second.filename().string() + " and " +
                            p.filename().string() + " (expected one file a name)");
  }
  if (files.empty())
    throw_input_error(dir.string(), "folder", "expected " + kind_files(kind) + ", found none");
  return files;
}

std::vector<FlowFilePair> pair_flow_files(const std::filesystem::path& pred_dir,
                                          const std::filesystem::path& gt_dir, LabelKind kind) {
  const auto pred = list_flow_files(pred_dir, kind);
  const auto gt = list_flow_files(gt_dir, kind);
  std::vector<std::string> pred_only, gt_only;
  for (const auto& [key, path] : pred)
    if (!gt.count(key)) pred_only.push_back(path.filename().string());
  for (const auto& [key, path] : gt)
    if (!pred.count(key)) gt_only.push_back(path.filename().string());
  if (!pred_only.empty())
    throw_input_error(pred_dir.string(), name_list(pred_only),
                      "no ground truth of the same name in " + gt_dir.string() +
                          (gt_only.empty() ? "" : " (ground truth without a prediction: " + name_list(gt_only) + ")"));
  if (!gt_only.empty())
    throw_input_error(gt_dir.string(), name_list(gt_only),
                      "no prediction of the same name in " + pred_dir.string());
  std::vector<FlowFilePair> pairs;
  for (const auto& [key, path] : pred) pairs.push_back({key, path, gt.at(key)});
  return pairs;
}

}  // namespace adf::eval
