#pragma once
// One `mist serve` per data folder: two servers on one job store would both recover each
// other's running jobs as their own and render them twice.
#include <filesystem>

namespace mist::server {

/// An exclusive flock(2) on the data folder itself (so it also works on a read-only folder,
/// where the store then reports its own error). Released when the object dies or the process
/// does, kill -9 included: nothing stale is left to clean up.
class DataFolderLock {
  public:
    /// Throws std::runtime_error naming the folder when another process holds it.
    explicit DataFolderLock(const std::filesystem::path& folder);
    ~DataFolderLock();
    DataFolderLock(const DataFolderLock&) = delete;
    DataFolderLock& operator=(const DataFolderLock&) = delete;

  private:
    int m_fd = -1;
};

}  // namespace mist::server
