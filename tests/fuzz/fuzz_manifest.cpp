// The dataset manifest (manifest.json) as `adf audit`, `adf report` and the Python loader's
// counterpart read it (audit/audit_dataset.h). The files an entry lists are created empty
// first (relative paths inside the dataset only), so that the reader gets past "file missing"
// to the entries themselves; their labels are then read, which fails on the empty files.
#include <nlohmann/json.hpp>

#include "adf/audit/audit_dataset.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;

void create_listed_files(const fs::path& dir, const nlohmann::json& files, int& budget) {
  for (const auto& [key, value] : files.items()) {
    if (value.is_object()) create_listed_files(dir, value, budget);
    if (!value.is_string() || budget <= 0) continue;
    const fs::path relative = fs::path(value.get<std::string>()).lexically_normal();
    const std::string text = relative.string();
    if (text.empty() || text.size() > 200 || relative.is_absolute() || text.starts_with("..") || text == ".") continue;
    // A path that another entry made a folder, or whose folder is a file, is left as it is.
    std::error_code ec;
    fs::create_directories((dir / relative).parent_path(), ec);
    if (!ec && !fs::is_directory(dir / relative)) adf::fuzz::write_file(dir / relative, nullptr, 0);
    --budget;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = adf::fuzz::fresh_scratch_dir() / "dataset";
  adf::fuzz::write_file(dir / "manifest.json", data, size);
  const nlohmann::json manifest = nlohmann::json::parse(data, data + size, nullptr, false);
  if (manifest.is_object() && manifest.contains("pairs") && manifest["pairs"].is_array()) {
    int budget = 64;
    for (const nlohmann::json& pair : manifest["pairs"])
      if (pair.is_object() && pair.contains("files") && pair["files"].is_object())
        create_listed_files(dir, pair["files"], budget);
  }
  adf::fuzz::expect_input_error_at_most([&] {
    const adf::audit::Dataset dataset = adf::audit::read_dataset(dir);
    for (const adf::audit::DatasetPair& pair : dataset.pairs)
      adf::fuzz::expect_input_error_at_most([&] { (void)adf::audit::read_pair_labels(pair); });
  });
  return 0;
}
