#include "server/store/data_folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace mist::server {

DataFolderLock::DataFolderLock(const std::filesystem::path& folder) {
    m_fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (m_fd < 0)
        throw std::runtime_error(folder.string() +
                                 ": cannot open the data folder: " + std::strerror(errno));
    if (::flock(m_fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        ::close(m_fd);
        m_fd = -1;
        if (err == EWOULDBLOCK)
            throw std::runtime_error(folder.string() +
                                     ": the data folder is in use by another mist serve; stop "
                                     "it or give this one another --data");
        throw std::runtime_error(folder.string() +
                                 ": cannot lock the data folder: " + std::strerror(err));
    }
}

DataFolderLock::~DataFolderLock() {
    if (m_fd >= 0) ::close(m_fd);
}

}  // namespace mist::server
