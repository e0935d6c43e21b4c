#include "server/jobs/job_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "renderer/film/image_io.h"
#include "server/scene_cache.h"

namespace mist::server {

std::string body_hash_hex(const std::string& text) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)SceneCache::content_hash(text));
    return buf;
}

namespace {

/// Flushes a file's (or a folder's) data to the disk; throws with errno's reason on failure.
void fsync_path(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw std::runtime_error(path.string() + ": cannot flush to disk: " + std::strerror(err));
    }
    ::close(fd);
}

}  // namespace

void write_image_atomically(const std::filesystem::path& path, const Film& film, float gamma) {
    const std::filesystem::path tmp = path.parent_path() / (".tmp-" + path.filename().string());
    try {
        write_image(tmp, film, gamma);
        fsync_path(tmp);
        std::filesystem::rename(tmp, path);
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
    }
    fsync_path(path.parent_path());
}

}  // namespace mist::server
