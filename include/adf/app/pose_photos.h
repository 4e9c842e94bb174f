#pragma once
// The photos of an unposed capture: which files are photos, whether their names read as the
// frames of a video (for the automatic matcher choice), and whether a SCENE argument already
// has poses or is a photo folder that `adf pose` must register first.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace adf::app {

// .jpg .jpeg .png .tif .tiff .bmp (any case): the formats COLMAP reads.
bool is_photo_file(const std::filesystem::path& path);

// The photo files directly in `folder`, sorted by name (subfolders are not searched).
std::vector<std::filesystem::path> list_photos(const std::filesystem::path& folder);

// True when every name (without extension) is one common prefix followed by a frame number,
// as video frames are named (frame_0001.jpg, 0002.png ...), and the numbers are distinct.
bool names_form_sequence(const std::vector<std::string>& names);

enum class Matcher { Auto, Sequential, Exhaustive, VocabTree };

// Auto: sequential when the names form a sequence and there are at least
// kSequentialMinPhotos of them (exhaustive matching costs n^2 pairs); else exhaustive below
// kVocabTreeMinPhotos photos and the vocabulary tree from there on (each photo matched with the
// photos that look most like it: on 250 unordered 800x533 photos ~2.5 minutes for the tree and
// its matching where exhaustive matching takes ~12, docs/benchmarks.md "Pose").
inline constexpr int kSequentialMinPhotos = 30;
inline constexpr int kVocabTreeMinPhotos = 100;
struct MatcherChoice {
  Matcher matcher = Matcher::Exhaustive;  // never Auto
  std::string reason;                     // one phrase for the progress output
};
MatcherChoice choose_matcher(Matcher requested, const std::vector<std::string>& names);
const char* matcher_name(Matcher matcher);  // "auto", "sequential", "exhaustive", "vocab-tree"

// True when `scene` is something load_scene reads as posed: a transforms*.json file, a folder
// holding transforms.json, a COLMAP model folder, or a folder holding sparse/0 or a model in sparse/.
bool has_poses(const std::filesystem::path& scene);

// The photo folder of an unposed capture: `scene` itself when it holds photos, else
// scene/images when that does. nullopt when neither holds a photo.
std::optional<std::filesystem::path> photo_folder(const std::filesystem::path& scene);

}  // namespace adf::app
