#include "adf/core/error.h"

#include <gtest/gtest.h>

namespace adf {
namespace {

std::string message(const std::string& file, const std::string& field, const std::string& what) {
  try {
    throw_input_error(file, field, what);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(InputError, IsFileFieldWhat) {
  EXPECT_EQ(message("scene/transforms.json", "frames[12].transform_matrix", "expected 4x4, got 3 rows"),
            "scene/transforms.json: frames[12].transform_matrix: expected 4x4, got 3 rows");
  EXPECT_EQ(message("a.png", "", "image file does not exist"), "a.png: image file does not exist");
}

// OpenImageIO's errors hold one line a cause ("Read error: ...\nPNG read error: ...\n").
TEST(InputError, MultiLineMessagesBecomeOneLine) {
  EXPECT_EQ(message("a.exr", "", "unreadable image (Read error\nbad chunk\n)"),
            "a.exr: unreadable image (Read error; bad chunk)");
  EXPECT_EQ(message("a.exr", "", "unreadable\n"), "a.exr: unreadable");
  EXPECT_EQ(message("a.exr", "", "one\n\ntwo"), "a.exr: one; two");
}

}  // namespace
}  // namespace adf
