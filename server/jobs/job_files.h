#pragma once
// What a job leaves behind (images, its preview, a comparison's outputs), written so that a
// crash never leaves a torn file, and the hash that tells an Idempotency-Key replay from a
// different body.
//
// JobFiles is the one API the jobs and the routes use, over two places:
//  - embedded (`mist serve --data`): the data folder, DATA/jobs/<id>/. Each image is written
//    under a temporary name, flushed and renamed where it is served, so what a crash leaves is
//    either the old file or the new one, and the recovery writes it again from the committed
//    units; its errors name the file and the system's reason (a full or read-only disk).
//  - farm (`mist serve --store`): the job store, so that any serve on the database (the
//    coordinator, a standby, one that took over) answers for any job, whichever process wrote
//    its files. Code that only writes or reads paths (OpenImageIO, the comparison engine) works
//    in the data folder, which is scratch here: what it writes is moved into the store.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "renderer/film/film.h"
#include "server/store/job_store.h"

namespace mist::server {

/// 64-bit FNV-1a of a request body (SceneCache::content_hash), as 16 hex digits.
std::string body_hash_hex(const std::string& text);

/// Writes through a temporary name, flushes it, renames, and flushes the folder, so that a
/// reader never sees a half-written file and a crash or power loss after the job says
/// succeeded never leaves an empty or torn one. A failed write leaves no temporary behind.
void write_image_atomically(const std::filesystem::path& path, const Film& film, float gamma);

class JobFiles {
  public:
    virtual ~JobFiles() = default;

    /// A running render's merged prefix, as preview.png (a render with a PNG only: the preview
    /// is what its image.png will be).
    virtual void write_preview(int64_t job, const Film& film, float gamma) = 0;
    /// A render's result, image.exr and image.png as asked for; then preview.png is image.png.
    virtual void write_images(int64_t job, const Film& film, float gamma, bool exr, bool png) = 0;
    /// The folder where code that writes files (write_comparison_outputs) writes the job's
    /// files; publish() makes what is in it the job's.
    virtual std::filesystem::path staging_dir(int64_t job) = 0;
    virtual void publish(int64_t job) = 0;
    /// The bytes of the job's file `name`; nullopt when it has none of that name.
    virtual std::optional<std::string> read(int64_t job, const std::string& name) = 0;
    /// The job's file `name` as a path, for code that reads paths: the file itself, or a copy
    /// written to `scratch` (the caller removes it). nullopt when the job has none of that name.
    virtual std::optional<std::filesystem::path> local_path(
        int64_t job, const std::string& name, const std::filesystem::path& scratch) = 0;
    /// Removes what this process keeps of a finished job; JobStore::remove drops the store's.
    virtual void remove(int64_t job) = 0;
};

/// Files in `jobs_dir`/<id>/ (embedded mode).
std::unique_ptr<JobFiles> folder_job_files(std::filesystem::path jobs_dir);
/// Files in `store`, encoded in `scratch_dir`/<id>/ (farm mode). `store` outlives the result.
std::unique_ptr<JobFiles> store_job_files(JobStore& store, std::filesystem::path scratch_dir);

}  // namespace mist::server
