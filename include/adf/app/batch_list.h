#pragma once
// The scenes of `adf batch`: read from a list file or a folder, named uniquely, and split into
// shards deterministically, so N machines share a list without talking to each other.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace adf::app {

struct BatchScene {
  int index = 0;                // position in the list (0-based), decides the shard
  std::filesystem::path path;   // as listed (relative entries resolved against the list's folder)
  std::string name;             // unique output folder name under ROOT
};

// `scenes` is a text file with one scene per line (blank lines and lines starting with '#' are
// skipped; surrounding whitespace is trimmed; relative paths are relative to the file's folder)
// or a folder whose subfolders (sorted by name, hidden ones skipped) are the scenes. Names are
// assigned by assign_scene_names. InputError when `scenes` is missing or lists no scene.
std::vector<BatchScene> read_scene_list(const std::filesystem::path& scenes);

// The name a path suggests: its last component, skipping the components that name the inside
// of a capture (images, sparse, 0, transforms*.json), with characters other than letters,
// digits, '.', '-' and '_' replaced by '_'. "captures/fox/images" -> "fox".
std::string scene_name_from_path(const std::filesystem::path& path);

// Unique names in list order: the first scene keeps its name; a later one with a taken name
// becomes "<parent>-<name>", then "<name>-2", "<name>-3" ... until unique.
void assign_scene_names(std::vector<BatchScene>& scenes);

struct Shard {
  int index = 0;
  int count = 1;
  // "k/N" with 0 <= k < N; InputError otherwise.
  static Shard parse(std::string_view text);
  bool owns(int scene_index) const { return scene_index % count == index; }
};

}  // namespace adf::app
