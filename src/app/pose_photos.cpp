#include "adf/app/pose_photos.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "adf/core/colmap.h"

namespace adf::app {

namespace fs = std::filesystem;

bool is_photo_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".bmp";
}

std::vector<fs::path> list_photos(const fs::path& folder) {
  std::vector<fs::path> photos;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return photos;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && is_photo_file(entry.path())) photos.push_back(entry.path());
  }
  std::sort(photos.begin(), photos.end());
  return photos;
}

bool names_form_sequence(const std::vector<std::string>& names) {
  if (names.empty()) return false;
  std::optional<std::string> common_prefix;
  std::set<unsigned long long> numbers;
  for (const std::string& name : names) {
    const std::string stem = fs::path(name).stem().string();
    std::size_t digits_begin = stem.size();
    while (digits_begin > 0 && std::isdigit(static_cast<unsigned char>(stem[digits_begin - 1])) != 0) --digits_begin;
    const std::size_t num_digits = stem.size() - digits_begin;
    if (num_digits == 0 || num_digits > 18) return false;
    const std::string prefix = stem.substr(0, digits_begin);
    if (!common_prefix) common_prefix = prefix;
    if (prefix != *common_prefix) return false;
    if (!numbers.insert(std::stoull(stem.substr(digits_begin))).second) return false;
  }
  return true;
}

const char* matcher_name(Matcher matcher) {
  switch (matcher) {
    case Matcher::Auto: return "auto";
    case Matcher::Sequential: return "sequential";
    case Matcher::Exhaustive: return "exhaustive";
    case Matcher::VocabTree: return "vocab-tree";
  }
  return "?";
}

MatcherChoice choose_matcher(Matcher requested, const std::vector<std::string>& names) {
  if (requested != Matcher::Auto) return {requested, "as requested"};
  const int n = static_cast<int>(names.size());
  const bool sequence = names_form_sequence(names);
  if (sequence && n >= kSequentialMinPhotos)
    return {Matcher::Sequential, "auto: " + std::to_string(n) + " photos named as the frames of a video"};
  if (!sequence && n >= kVocabTreeMinPhotos)
    return {Matcher::VocabTree, "auto: " + std::to_string(n) + " photos whose names do not form a numbered sequence"};
  if (!sequence) return {Matcher::Exhaustive, "auto: the names do not form a numbered sequence"};
  return {Matcher::Exhaustive, "auto: a small set (" + std::to_string(n) + " < " +
                                   std::to_string(kSequentialMinPhotos) + " photos)"};
}

bool has_poses(const fs::path& scene) {
  std::error_code ec;
  if (fs::is_regular_file(scene, ec)) {
    const std::string name = scene.filename().string();
    return name.starts_with("transforms") && scene.extension() == ".json";
  }
  if (!fs::is_directory(scene, ec)) return false;
  if (fs::is_regular_file(scene / "transforms.json", ec)) return true;
  if (is_colmap_model_dir(scene) || is_colmap_model_dir(scene / "sparse" / "0") || is_colmap_model_dir(scene / "sparse"))
    return true;
  return false;
}

std::optional<fs::path> photo_folder(const fs::path& scene) {
  if (!list_photos(scene).empty()) return scene;
  if (!list_photos(scene / "images").empty()) return scene / "images";
  return std::nullopt;
}

}  // namespace adf::app
