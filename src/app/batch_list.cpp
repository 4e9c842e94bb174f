#include "adf/app/batch_list.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <set>

#include "adf/core/error.h"

namespace adf::app {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto is_space = [](unsigned char c) { return std::isspace(c) != 0; };
  auto begin = std::find_if_not(s.begin(), s.end(), is_space);
  auto end = std::find_if_not(s.rbegin(), s.rend(), is_space).base();
  return begin < end ? std::string(begin, end) : std::string();
}

bool names_capture_inside(const fs::path& component) {
  const std::string name = component.string();
  return name.empty() || name == "." || name == "images" || name == "sparse" || name == "0" ||
         (name.starts_with("transforms") && component.extension() == ".json");
}

std::string sanitized(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '.' && c != '-' && c != '_') c = '_';
  if (out.empty() || out == "." || out == "..") out = "scene";
  return out;
}

}  // namespace

std::string scene_name_from_path(const fs::path& path) {
  fs::path p = path.lexically_normal();
  while (p.has_relative_path() && names_capture_inside(p.filename())) p = p.parent_path();
  return sanitized(p.filename().string());
}

void assign_scene_names(std::vector<BatchScene>& scenes) {
  std::set<std::string> taken;
  for (BatchScene& scene : scenes) {
    std::string name = scene_name_from_path(scene.path);
    if (taken.contains(name)) {
      fs::path p = scene.path.lexically_normal();
      while (p.has_relative_path() && names_capture_inside(p.filename())) p = p.parent_path();
      const std::string parent = p.parent_path().filename().string();
      if (!parent.empty()) name = sanitized(parent + "-" + name);
    }
    if (taken.contains(name)) {
      const std::string base = name;
      for (int k = 2; taken.contains(name); ++k) name = base + "-" + std::to_string(k);
    }
    taken.insert(name);
    scene.name = name;
  }
}

std::vector<BatchScene> read_scene_list(const fs::path& list) {
  std::vector<BatchScene> scenes;
  std::error_code ec;
  if (fs::is_directory(list, ec)) {
    std::vector<fs::path> dirs;
    for (const fs::directory_entry& e : fs::directory_iterator(list))
      if (e.is_directory() && !e.path().filename().string().starts_with(".")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& d : dirs) scenes.push_back({static_cast<int>(scenes.size()), d, {}});
  } else if (fs::is_regular_file(list, ec)) {
    std::ifstream in(list);
    std::string line;
    while (std::getline(in, line)) {
      const std::string entry = trim(line);
      if (entry.empty() || entry.starts_with("#")) continue;
      fs::path path(entry);
      if (path.is_relative()) path = list.parent_path() / path;
      scenes.push_back({static_cast<int>(scenes.size()), path.lexically_normal(), {}});
    }
  } else {
    throw_input_error(list.string(), "SCENES", "expected a list file (one scene per line) or a folder of scenes");
  }
  if (scenes.empty())
    throw_input_error(list.string(), "SCENES", "expected at least one scene (a line that is no comment, or a subfolder)");
  assign_scene_names(scenes);
  return scenes;
}

Shard Shard::parse(std::string_view text) {
  Shard shard;
  const std::size_t slash = text.find('/');
  const auto parse_int = [](std::string_view s, int& value) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), value);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  if (slash == std::string_view::npos || !parse_int(text.substr(0, slash), shard.index) ||
      !parse_int(text.substr(slash + 1), shard.count) || shard.count < 1 || shard.index < 0 ||
      shard.index >= shard.count)
    throw_input_error("adf batch", "--shard", "expected k/N with 0 <= k < N, got '" + std::string(text) + "'");
  return shard;
}

}  // namespace adf::app
