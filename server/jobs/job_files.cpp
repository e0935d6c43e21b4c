#include "server/jobs/job_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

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

namespace {

namespace fs = std::filesystem;

std::optional<std::string> read_file(const fs::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return std::nullopt;
    std::ostringstream ss;
    ss << f.rdbuf();
    return std::move(ss).str();
}

class FolderJobFiles final : public JobFiles {
  public:
    explicit FolderJobFiles(fs::path jobs_dir) : m_jobs_dir(std::move(jobs_dir)) {}

    void write_preview(int64_t job, const Film& film, float gamma) override {
        const fs::path dir = job_dir(job);
        fs::create_directories(dir);
        write_image_atomically(dir / "preview.png", film, gamma);
    }

    void write_images(int64_t job, const Film& film, float gamma, bool exr, bool png) override {
        const fs::path dir = job_dir(job);
        fs::create_directories(dir);
        if (exr) write_image_atomically(dir / "image.exr", film, gamma);
        if (png) write_image_atomically(dir / "image.png", film, gamma);
        std::error_code ec;
        fs::remove(dir / "preview.png", ec);
        if (png) fs::copy_file(dir / "image.png", dir / "preview.png", ec);
    }

    fs::path staging_dir(int64_t job) override { return job_dir(job); }
    void publish(int64_t) override {}  // written in place

    std::optional<std::string> read(int64_t job, const std::string& name) override {
        return read_file(job_dir(job) / name);
    }

    std::optional<fs::path> local_path(int64_t job, const std::string& name,
                                       const fs::path&) override {
        const fs::path path = job_dir(job) / name;
        if (!fs::exists(path)) return std::nullopt;
        return path;
    }

    void remove(int64_t job) override {
        std::error_code ec;
        fs::remove_all(job_dir(job), ec);
    }

  private:
    fs::path job_dir(int64_t job) const { return m_jobs_dir / std::to_string(job); }
    fs::path m_jobs_dir;
};

class StoreJobFiles final : public JobFiles {
  public:
    StoreJobFiles(JobStore& store, fs::path scratch_dir)
        : m_store(store), m_scratch_dir(std::move(scratch_dir)) {}

    void write_preview(int64_t job, const Film& film, float gamma) override {
        m_store.put_file(job, "preview.png", encode(job, "preview.png", film, gamma));
    }

    void write_images(int64_t job, const Film& film, float gamma, bool exr, bool png) override {
        // One transaction: a reader gets the old preview or the final image and preview.
        std::vector<JobFile> files;
        if (exr) files.push_back({"image.exr", encode(job, "image.exr", film, gamma)});
        if (png) {
            std::string bytes = encode(job, "image.png", film, gamma);
            files.push_back({"image.png", bytes});
            files.push_back({"preview.png", std::move(bytes)});
        }
        if (!files.empty()) m_store.put_files(job, files);
    }

    fs::path staging_dir(int64_t job) override { return job_dir(job) / "outputs"; }

    void publish(int64_t job) override {
        const fs::path dir = staging_dir(job);
        std::error_code ec;
        try {
            std::vector<JobFile> files;
            for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
                if (!e.is_regular_file()) continue;
                std::optional<std::string> bytes = read_file(e.path());
                if (!bytes) throw std::runtime_error(e.path().string() + ": cannot be read back");
                files.push_back({e.path().filename().string(), std::move(*bytes)});
            }
            m_store.put_files(job, files);
        } catch (...) {
            fs::remove_all(dir, ec);
            throw;
        }
        fs::remove_all(dir, ec);
    }

    std::optional<std::string> read(int64_t job, const std::string& name) override {
        return m_store.get_file(job, name);
    }

    std::optional<fs::path> local_path(int64_t job, const std::string& name,
                                       const fs::path& scratch) override {
        const std::optional<std::string> bytes = m_store.get_file(job, name);
        if (!bytes) return std::nullopt;
        fs::create_directories(scratch.parent_path());
        std::ofstream f(scratch, std::ios::binary | std::ios::trunc);
        f.write(bytes->data(), std::streamsize(bytes->size()));
        f.close();
        if (!f) throw std::runtime_error(scratch.string() + ": cannot write a copy of " + name);
        return scratch;
    }

    void remove(int64_t job) override {
        std::error_code ec;
        fs::remove_all(job_dir(job), ec);
    }

  private:
    fs::path job_dir(int64_t job) const { return m_scratch_dir / std::to_string(job); }

    /// The file OpenImageIO writes for `name`, as bytes. Through a scratch file: the renderer
    /// writes images by path (as the embedded server serves them), so the store holds the very
    /// bytes an embedded server would, without a second, in-memory way of writing each format.
    std::string encode(int64_t job, const std::string& name, const Film& film, float gamma) {
        const fs::path dir = job_dir(job);
        fs::create_directories(dir);
        const fs::path tmp = dir / (".tmp-" + name);
        std::error_code ec;
        try {
            write_image(tmp, film, gamma);
            std::optional<std::string> bytes = read_file(tmp);
            if (!bytes) throw std::runtime_error(tmp.string() + ": cannot be read back");
            fs::remove(tmp, ec);
            fs::remove(dir, ec);  // when empty: nothing of a render stays here
            return std::move(*bytes);
        } catch (...) {
            fs::remove(tmp, ec);
            throw;
        }
    }

    JobStore& m_store;
    fs::path m_scratch_dir;
};

}  // namespace

std::unique_ptr<JobFiles> folder_job_files(std::filesystem::path jobs_dir) {
    return std::make_unique<FolderJobFiles>(std::move(jobs_dir));
}

std::unique_ptr<JobFiles> store_job_files(JobStore& store, std::filesystem::path scratch_dir) {
    return std::make_unique<StoreJobFiles>(store, std::move(scratch_dir));
}

}  // namespace mist::server
