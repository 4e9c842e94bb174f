#include "adf/core/folder_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf {
namespace {

namespace fs = std::filesystem;

std::string message_of_second_lock(const fs::path& folder) {
  try {
    FolderLock second(folder, "adf bake");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FolderLock, SecondHolderIsRefusedWithTheFirstNamed) {
  const fs::path folder = test::temp_dir("folder_lock_second") / "out";  // created by the lock
  {
    const FolderLock first(folder, "adf run");
    EXPECT_TRUE(fs::exists(FolderLock::lock_path(folder)));
    const std::string message = message_of_second_lock(folder);
    EXPECT_NE(message.find(".adf.lock"), std::string::npos) << message;
    EXPECT_NE(message.find("in use by adf run (pid " + std::to_string(::getpid())), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;  // one line
  }
  // Released: the file is gone and the folder can be locked again.
  EXPECT_FALSE(fs::exists(FolderLock::lock_path(folder)));
  EXPECT_EQ(message_of_second_lock(folder), "");
}

TEST(FolderLock, LockOfAKilledProcessIsTakenOver) {
  const fs::path folder = test::temp_dir("folder_lock_stale");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const FolderLock lock(folder, "adf bake");
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(ready[1], &byte, 1);
    ::pause();  // until SIGKILL: the destructor never runs
    ::_exit(0);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  // Held by the live child: refused, naming it.
  const std::string message = message_of_second_lock(folder);
  EXPECT_NE(message.find("pid " + std::to_string(child)), std::string::npos) << message;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(ready[0]);
  ::close(ready[1]);
  // The dead child's file is still there, with its pid, but its flock went with it.
  ASSERT_TRUE(fs::exists(FolderLock::lock_path(folder)));
  std::stringstream text;
  text << std::ifstream(FolderLock::lock_path(folder)).rdbuf();
  EXPECT_NE(text.str().find(std::to_string(child)), std::string::npos);
  std::optional<FolderLock> taken;
  EXPECT_NO_THROW(taken.emplace(folder, "adf bake"));
  text.str("");
  text << std::ifstream(FolderLock::lock_path(folder)).rdbuf();
  EXPECT_NE(text.str().find("\"pid\":" + std::to_string(::getpid())), std::string::npos) << text.str();
}

TEST(FolderLock, UnwritableFolderIsAnInputErrorNamingIt) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  const fs::path folder = test::temp_dir("folder_lock_ro");
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    FolderLock lock(folder, "adf bake");
    ADD_FAILURE() << "locked a read-only folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(".adf.lock"), std::string::npos) << e.what();
  }
  fs::permissions(folder, fs::perms::owner_all);
}

}  // namespace
}  // namespace adf
