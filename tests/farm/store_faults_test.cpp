// The database refusing writes, with a real `mist serve --store`: a read-only database answers
// 503 store_unavailable, a full disk 507 storage_full, both with Retry-After and nothing stored;
// once the fault is gone the same request succeeds and the job renders. These are the farm's
// counterparts of the embedded store's full and read-only data-folder tests
// (tests/server/faults_test.cpp).
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>

#include "server/store/pg_connection.h"
#include "tests/farm/support/farm.h"
#include "tests/support/process.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

TEST(FarmStoreFaults, AReadOnlyDatabaseAnswers503AndRecovers) {
    Farm farm("read-only");
    MistServer& serve = farm.add_serve();
    serve.start();
    server::PgConnection admin = server::PgConnection::connect(farm.pg().uri(), 5);
    // A configuration reload reaches the serve's open session too (a user-level setting it
    // has not set itself).
    admin.exec("ALTER SYSTEM SET default_transaction_read_only = on");
    admin.exec("SELECT pg_reload_conf()");
    admin.exec("SET default_transaction_read_only = off");
    Reply r;
    for (int i = 0; i < 100; ++i) {  // the reload reaches the backend at its next command
        r = serve.post_json("/v1/jobs", cornell_job(16, 16, 1));
        if (r.status != 202) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_EQ(r.status, 503) << r.describe();
    EXPECT_EQ(r.error_code(), "store_unavailable");
    EXPECT_TRUE(r.has_header("Retry-After"));
    EXPECT_EQ(serve.get("/readyz").status, 503) << "ready while the store refuses writes";
    const size_t before = serve.list_all().size();
    admin.exec("ALTER SYSTEM RESET default_transaction_read_only");
    admin.exec("SELECT pg_reload_conf()");
    Reply ok;
    for (int i = 0; i < 100; ++i) {
        ok = serve.post_json("/v1/jobs", cornell_job(16, 16, 1));
        if (ok.status == 202) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(ok.status, 202) << ok.describe();
    EXPECT_EQ(serve.list_all().size(), before + 1) << "a refused request stored something";
    farm.add_worker("w");
    EXPECT_EQ(serve.wait_finished(job_id(ok.json_body()), 60)["status"], "succeeded");
}

/// The test process's own mount namespace, so that a tmpfs it mounts is seen by the
/// PostgreSQL server it starts and by nothing else.
bool private_mounts() {
    if (unshare(CLONE_NEWNS) != 0) return false;
    return mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
}

TEST(FarmStoreFaults, AFullDiskAnswers507AndRecovers) {
    if (!private_mounts()) GTEST_SKIP() << "needs CAP_SYS_ADMIN for a private tmpfs";
    Farm farm("full-disk");
    // The jobs' and units' tables on a 2 MiB tmpfs tablespace; everything else on the disk.
    // It lies in the server's own folder: the postgres user may not pass through the test's
    // (CI's clone is in a folder only root enters).
    const fs::path small = farm.pg().data_dir().parent_path() / "small-tablespace";
    fs::create_directories(small);
    ASSERT_EQ(mount("mist-full", small.c_str(), "tmpfs", 0, "size=2m,mode=0700"), 0);
    ASSERT_EQ(run_command("chown postgres " + small.string()).exit_code, 0);
    MistServer& serve = farm.add_serve();
    serve.start();
    server::PgConnection admin = server::PgConnection::connect(farm.pg().uri(), 5);
    admin.exec("CREATE TABLESPACE small LOCATION '" + small.string() + "'");
    admin.exec("ALTER TABLE mist_jobs SET TABLESPACE small");
    admin.exec("ALTER TABLE mist_units SET TABLESPACE small");
    admin.exec("CREATE TABLE filler (x TEXT) TABLESPACE small");
    // Fill it: rows of 7 KB (stored inline, not compressed: random-looking text) until the
    // server says the disk is full.
    bool full = false;
    for (int i = 0; i < 1000 && !full; ++i) {
        try {
            admin.exec(
                "INSERT INTO filler SELECT string_agg(md5(random()::text), '') FROM "
                "generate_series(1, 220)");
        } catch (const server::PgError& e) {
            ASSERT_EQ(e.sqlstate, "53100") << e.what();
            full = true;
        }
    }
    ASSERT_TRUE(full) << "the tablespace never filled";
    const Reply r = serve.post_json("/v1/jobs", cornell_job(16, 16, 1));
    EXPECT_EQ(r.status, 507) << r.describe();
    EXPECT_EQ(r.error_code(), "storage_full");
    EXPECT_TRUE(r.has_header("Retry-After"));
    EXPECT_TRUE(serve.list_all().empty()) << "a refused request stored something";
    admin.exec("DROP TABLE filler");
    const Reply ok = serve.post_json("/v1/jobs", cornell_job(16, 16, 1));
    ASSERT_EQ(ok.status, 202) << ok.describe();
    farm.add_worker("w");
    EXPECT_EQ(serve.wait_finished(job_id(ok.json_body()), 60)["status"], "succeeded");
    admin = server::PgConnection();
    // The server stops before its tablespace's tmpfs is unmounted, so that the server's folder
    // can then be removed whole.
    farm.pg().stop();
    umount(small.c_str());
}

}  // namespace
}  // namespace mist::test
