#include "adf/app/pose_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "adf/app/colmap_progress.h"
#include "adf/app/progress_line.h"
#include "adf/app/subprocess.h"
#include "adf/core/atomic_file.h"
#include "adf/core/colmap.h"
#include "adf/core/error.h"
#include "adf/core/image.h"

namespace adf::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCameraModels[] = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL",
                                         "OPENCV", "FULL_OPENCV", "OPENCV_FISHEYE"};

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string join_names(const std::vector<std::string>& names, std::size_t max_names) {
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < max_names; ++i) text.append(i == 0 ? "" : ", ").append(names[i]);
  if (names.size() > max_names) text.append(" and ").append(std::to_string(names.size() - max_names)).append(" more");
  return text;
}

// Photos appear in OUT/images under their own names, as symbolic links to the originals (a copy
// where the file system has no links). An entry left by an earlier, interrupted run is replaced.
void link_photos(const std::vector<fs::path>& photos, const fs::path& image_dir) {
  fs::create_directories(image_dir);
  for (const fs::path& photo : photos) {
    const fs::path target = fs::absolute(photo).lexically_normal();
    const fs::path link = image_dir / photo.filename();
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(link, ec);
    if (fs::is_symlink(status)) {
      fs::remove(link);
    } else if (fs::exists(status)) {
      if (fs::is_regular_file(status) && fs::file_size(link) == fs::file_size(target)) continue;  // copied earlier
      throw_input_error(link.string(), "images", "a different file of this name is in the way of the photo link");
    }
    fs::create_symlink(target, link, ec);
    if (ec) fs::copy_file(target, link);
  }
}

// The last `bytes` of a file from `offset` on (what a running step has logged lately).
std::string log_tail(const fs::path& file, std::uintmax_t offset, std::uintmax_t bytes) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size <= offset) return {};
  const std::uintmax_t from = std::max(offset, size > bytes ? size - bytes : 0);
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(from));
  std::string text(static_cast<size_t>(size - from), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

// One COLMAP step: a header in the log, the child's output appended, progress (k of n and an ETA
// from the lines COLMAP logs, colmap_progress.h), an elapsed-time line. Returns the failure
// ("exit status 1: <last log line>"), empty on success.
std::string run_colmap_step(int index, const std::string& title, const std::vector<std::string>& argv,
                            const fs::path& log_file, long n_photos) {
  {
    std::ofstream log(log_file, std::ios::app);
    log << "\n==== adf pose: step " << index << "/3: " << title << "\n====";
    for (const std::string& a : argv) log << ' ' << a;
    log << "\n";
  }
  std::error_code ec;
  const std::uintmax_t log_start = fs::file_size(log_file, ec);
  std::fprintf(stderr, "adf pose: [%d/3] %s\n", index, title.c_str());
  const auto start = Clock::now();
  ChildProcess child(argv, log_file);
  ProgressLine line(15.0);
  const char* unit = argv[1] == "feature_extractor" ? "photo" : argv[1] == "mapper" ? "registered" :
                     argv[1] == "exhaustive_matcher" ? "block" : "photo";
  for (int tick = 0; !child.poll(); ++tick) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (tick % 5 != 0) continue;  // the log is read twice a second
    const double elapsed = seconds_since(start);
    std::string text = "pose: [" + std::to_string(index) + "/3] " + argv[1] + ": ";
    if (const auto p = parse_colmap_progress(log_tail(log_file, log_start, 8192), n_photos)) {
      text += std::string(unit) + " " + std::to_string(p->done) + " of " + std::to_string(p->total) + ", " +
              format_duration(elapsed);
      const double eta = eta_seconds(*p, elapsed);
      if (eta >= 0.0 && argv[1] != "mapper") text += ", ETA " + format_duration(eta);
    } else {
      text += "running, " + format_duration(elapsed);
    }
    line.update(text);
  }
  line.finish();
  if (!child.succeeded()) return child.status() + ": " + last_matching_line(log_file, "");
  std::fprintf(stderr, "adf pose: [%d/3] %s done in %.1f s\n", index, argv[1].c_str(), seconds_since(start));
  return {};
}

void require_success(const std::string& tool, const std::string& failure, const fs::path& log_file) {
  if (!failure.empty())
    throw std::runtime_error("colmap " + tool + " failed (" + failure + "); log: " + log_file.string());
}

struct Registered {
  fs::path model_dir;
  std::vector<std::string> names;
};

// The model of COLMAP's output folder (sparse/0, sparse/1, ...) with the most registered photos.
Registered best_model(const fs::path& sparse_dir, const fs::path& image_dir) {
  Registered best;
  std::error_code ec;
  if (!fs::is_directory(sparse_dir, ec)) return best;
  std::vector<fs::path> dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(sparse_dir))
    if (e.is_directory() && is_colmap_model_dir(e.path())) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& dir : dirs) {
    const Scene model = read_colmap_model(dir, image_dir, MissingImages::Ignore);
    if (model.views.size() > best.names.size()) {
      best.model_dir = dir;
      best.names.clear();
      for (const View& v : model.views) best.names.push_back(v.name);
      std::sort(best.names.begin(), best.names.end());
    }
  }
  return best;
}

}  // namespace

void PoseJob::check() const {
  if (photos.empty()) throw_input_error("adf pose", "PHOTOS", "expected a folder of photos");
  if (out.empty()) throw_input_error("adf pose", "--out", "expected the scene folder to write");
  if (std::find(std::begin(kCameraModels), std::end(kCameraModels), camera_model) == std::end(kCameraModels))
    throw_input_error("adf pose", "--camera-model",
                      "expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV or "
                      "OPENCV_FISHEYE (the models the scene loader reads), got '" + camera_model + "'");
  if (threads < 0) throw_input_error("adf pose", "--threads", "expected >= 0 (0: all cores)");
  if (max_image_size < 0) throw_input_error("adf pose", "--max-image-size", "expected >= 0 pixels (0: COLMAP's default)");
  if (min_inliers < 0) throw_input_error("adf pose", "--min-inliers", "expected >= 0 (0: COLMAP's defaults)");
  if (!(min_registered >= 0.0 && min_registered <= 1.0))
    throw_input_error("adf pose", "--min-registered", "expected a fraction in [0, 1]");
  if (first_octave != kFirstOctaveAuto && (first_octave < -1 || first_octave > 3))
    throw_input_error("adf pose", "--first-octave", "expected auto or -1 .. 3");
  if (max_features < 64) throw_input_error("adf pose", "--max-features", "expected >= 64 features a photo");
  if (vocab_tree_images < 1) throw_input_error("adf pose", "--vocab-tree-images", "expected >= 1 photo");
  if (overlap < 1) throw_input_error("adf pose", "--overlap", "expected >= 1 photos");
  if (!(ba_global_ratio >= 1.01 && ba_global_ratio <= 10.0))
    throw_input_error("adf pose", "--ba-global-ratio", "expected a growth factor in [1.01, 10]");
  if (ba_global_iterations < 1) throw_input_error("adf pose", "--ba-global-iterations", "expected >= 1");
}



int PoseJob::first_octave_for(int photo_side) const {
  if (first_octave != kFirstOctaveAuto) return first_octave;
  const int side = max_image_size > 0 ? std::min(photo_side, max_image_size) : photo_side;
  return side >= kFirstOctaveAutoMinSide ? 0 : -1;
}

bool pose_complete(const fs::path& out) { return is_colmap_model_dir(out / "sparse" / "0"); }

PoseSummary run_pose_job(const PoseJob& job) {
  job.check();
  const auto start = Clock::now();
  std::error_code ec;
  if (!fs::is_directory(job.photos, ec))
    throw_input_error(job.photos.string(), "PHOTOS", "expected a folder of photos, found no such folder");
  const std::vector<fs::path> photos = list_photos(job.photos);
  if (photos.empty())
    throw_input_error(job.photos.string(), "PHOTOS", "expected photos (.jpg, .jpeg, .png, .tif, .tiff, .bmp), found none");
  if (pose_complete(job.out))
    throw_input_error(job.out.string(), "sparse/0", "already holds a COLMAP model (remove it to pose again)");
  const std::optional<fs::path> colmap = find_executable("colmap");
  if (!colmap)
    throw_input_error("adf pose", "colmap",
                      "COLMAP is not installed (no colmap on PATH); install the Debian package colmap "
                      "(tools/install-deps)");

  fs::create_directories(job.out);
  const fs::path image_dir = job.out / "images";
  if (!(fs::exists(image_dir) && fs::equivalent(image_dir, job.photos))) link_photos(photos, image_dir);
  std::vector<std::string> names;
  for (const fs::path& p : photos) names.push_back(p.filename().string());

  const MatcherChoice matcher = choose_matcher(job.matcher, names);
  const fs::path work = job.out / "colmap-work";  // an interrupted run's leftovers are discarded
  fs::remove_all(work);
  fs::create_directories(work / "sparse");
  const fs::path log_file = job.out / "colmap.log";
  fs::remove(log_file, ec);
  const std::string database = (work / "database.db").string();
  const std::string threads = std::to_string(job.threads > 0 ? job.threads : -1);
  const Eigen::Vector2i first_size = read_image_size(photos.front());
  const int first_octave = job.first_octave_for(std::max(first_size.x(), first_size.y()));
  std::fprintf(stderr, "adf pose: %zu photos in %s -> %s (COLMAP log: %s)\n", photos.size(), job.photos.c_str(),
               job.out.c_str(), log_file.c_str());

  std::vector<std::string> extract = {colmap->string(), "feature_extractor", "--database_path", database,
                                      "--image_path", image_dir.string(), "--ImageReader.single_camera", "1",
                                      "--ImageReader.camera_model", job.camera_model,
                                      "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", threads,
                                      "--SiftExtraction.first_octave", std::to_string(first_octave),
                                      "--SiftExtraction.max_num_features", std::to_string(job.max_features)};
  if (job.max_image_size > 0) {
    extract.push_back("--SiftExtraction.max_image_size");
    extract.push_back(std::to_string(job.max_image_size));
  }
  require_success("feature_extractor",
                  run_colmap_step(1, "feature extraction (CPU SIFT, one " + job.camera_model + " camera)", extract,
                                  log_file, static_cast<long>(photos.size())),
                  log_file);

  const bool sequential = matcher.matcher == Matcher::Sequential;
  const bool vocab_tree = matcher.matcher == Matcher::VocabTree;
  const std::string matcher_tool = sequential ? "sequential_matcher" : vocab_tree ? "vocab_tree_matcher" : "exhaustive_matcher";
  const std::string matching_title = std::string(matcher_name(matcher.matcher)) + " matching (" + matcher.reason + ")";
  std::vector<std::string> match = {colmap->string(), matcher_tool, "--database_path", database,
                                    "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads};
  if (sequential)
    match.insert(match.end(), {"--SequentialMatching.overlap", std::to_string(job.overlap),
                               "--SequentialMatching.quadratic_overlap", job.quadratic_overlap ? "1" : "0"});
  if (vocab_tree) {
    const std::string tree = (work / "vocab_tree.bin").string();
    // COLMAP aborts when asked for more training photos than there are; a small set gets fewer
    // words than its features (~300 a photo at the least that register).
    const auto n_photos = static_cast<long>(photos.size());
    const long training_photos = std::min<long>(kVocabTreeTrainingPhotos, n_photos);
    const long words = std::min<long>(kVocabTreeWords, 64 * n_photos);
    const std::vector<std::string> build = {colmap->string(), "vocab_tree_builder", "--database_path", database,
                                            "--vocab_tree_path", tree,
                                            "--num_visual_words", std::to_string(words),
                                            "--num_iterations", std::to_string(kVocabTreeIterations),
                                            "--max_num_images", std::to_string(training_photos)};
    require_success("vocab_tree_builder",
                    run_colmap_step(2, matching_title + ": the vocabulary tree of the photos' features", build,
                                    log_file, n_photos),
                    log_file);
    match.insert(match.end(), {"--VocabTreeMatching.vocab_tree_path", tree, "--VocabTreeMatching.num_images",
                               std::to_string(job.vocab_tree_images)});
  }
  require_success(matcher_tool, run_colmap_step(2, matching_title, match, log_file, static_cast<long>(photos.size())),
                  log_file);
  // The mapper fails outright when nothing matched: that is a registration failure like an empty result.
  // Mapper.min_model_size 3 (COLMAP: 10) keeps a small partial model, so that a partial
  // registration is reported with its photos instead of as no model at all.
  std::vector<std::string> mapper = {colmap->string(), "mapper", "--database_path", database, "--image_path",
                                     image_dir.string(), "--output_path", (work / "sparse").string(),
                                     "--Mapper.num_threads", threads, "--Mapper.min_model_size", "3",
                                     "--Mapper.ba_global_images_ratio", std::to_string(job.ba_global_ratio),
                                     "--Mapper.ba_global_points_ratio", std::to_string(job.ba_global_ratio),
                                     "--Mapper.ba_global_max_num_iterations", std::to_string(job.ba_global_iterations)};
  if (job.min_inliers > 0)
    mapper.insert(mapper.end(), {"--Mapper.abs_pose_min_num_inliers", std::to_string(job.min_inliers),
                                 "--Mapper.init_min_num_inliers", std::to_string(2 * job.min_inliers)});
  const std::string mapper_failure =
      run_colmap_step(3, "mapping (incremental)", mapper, log_file, static_cast<long>(photos.size()));

  const Registered best = best_model(work / "sparse", image_dir);
  PoseSummary summary;
  summary.photos = static_cast<int>(photos.size());
  summary.registered = static_cast<int>(best.names.size());
  summary.matcher = matcher.matcher;
  for (const std::string& name : names)
    if (!std::binary_search(best.names.begin(), best.names.end(), name)) summary.unregistered.push_back(name);
  if (summary.registered == 0)
    throw_input_error(job.photos.string(), "registration",
                      "COLMAP registered no model from the " + std::to_string(summary.photos) +
                          " photos (too little texture or overlap?" +
                          (mapper_failure.empty() ? std::string() : "; mapper: " + mapper_failure) + "); see " +
                          log_file.string());
  const double fraction = static_cast<double>(summary.registered) / summary.photos;
  if (fraction < job.min_registered) {
    char minimum[32];
    std::snprintf(minimum, sizeof minimum, "%g", job.min_registered);
    throw_input_error(job.photos.string(), "registration",
                      "only " + std::to_string(summary.registered) + " of " + std::to_string(summary.photos) +
                          " photos registered (below --min-registered " + minimum +
                          "); not registered: " + join_names(summary.unregistered, 10) + "; see " + log_file.string());
  }
  if (!summary.unregistered.empty())
    std::fprintf(stderr, "adf pose: warning: %d of %d photos registered; not registered: %s\n", summary.registered,
                 summary.photos, join_names(summary.unregistered, 50).c_str());

  summary.seconds = seconds_since(start);
  const nlohmann::json record = {{"photos", summary.photos},
                                 {"registered", summary.registered},
                                 {"unregistered", summary.unregistered},
                                 {"matcher", matcher_name(summary.matcher)},
                                 {"camera_model", job.camera_model},
                                 {"options", {{"max_image_size", job.max_image_size},
                                              {"first_octave", first_octave},
                                              {"max_features", job.max_features},
                                              {"overlap", job.overlap},
                                              {"quadratic_overlap", job.quadratic_overlap},
                                              {"vocab_tree_images", job.vocab_tree_images},
                                              {"ba_global_ratio", job.ba_global_ratio},
                                              {"ba_global_iterations", job.ba_global_iterations},
                                              {"min_inliers", job.min_inliers}}},
                                 {"source", fs::absolute(job.photos).lexically_normal().string()},
                                 {"seconds", summary.seconds}};
  write_text_atomically(job.out / "pose.json", record.dump(2) + "\n");
  // Moving the model in is the last step: OUT/sparse/0 exists only when the pose is complete.
  fs::create_directories(job.out / "sparse");
  fs::remove_all(job.out / "sparse" / "0");
  fs::rename(best.model_dir, job.out / "sparse" / "0");
  fs::remove_all(work);
  std::fprintf(stderr, "adf pose: %d of %d photos registered in %.1f s; scene %s\n", summary.registered,
               summary.photos, summary.seconds, job.out.c_str());
  return summary;
}

}  // namespace adf::app
