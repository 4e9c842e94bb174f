#pragma once
// One writer an output folder (adf bake's dataset, adf run's and so adf batch's scene folders).
//
// The lock is an advisory flock(2) on FOLDER/.adf.lock, which holds the holder's host, pid and
// command. The kernel drops a flock when its process dies, however it dies (SIGKILL included), so
// a lock left by a dead process is free: the next process takes it over without a stale-lock
// heuristic. A second process on the same folder gets an InputError naming the holder:
//   "OUT/.adf.lock: in use by adf bake (pid 4242 on node17, since 2026-12-20T01:02:03Z); ..."
// flock works across the machines of an NFSv4 or Lustre mount that supports it (the usual
// cluster case); where the file system does not lock across machines, the lock is per machine.
#include <filesystem>
#include <string>

namespace adf {

class FolderLock {
 public:
  // Creates `folder` when missing, then takes its lock or throws InputError (held by another
  // process, or the folder cannot be written).
  FolderLock(const std::filesystem::path& folder, const std::string& command);
  ~FolderLock();  // releases the lock and removes the lock file
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static std::filesystem::path lock_path(const std::filesystem::path& folder);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace adf
