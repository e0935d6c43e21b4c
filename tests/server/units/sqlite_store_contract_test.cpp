// The store contract (tests/support/job_store_contract.h) against the embedded SQLite store,
// each case on a fresh file.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/job_store_contract.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

class SqliteContract : public ::testing::Test {
  public:
    explicit SqliteContract(const store_contract::Case& c) : m_case(c) {}
    void TestBody() override {
        const std::filesystem::path dir =
            std::filesystem::path(MIST_TEST_OUTPUT_DIR) / "sqlite_contract" / m_case.name;
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
        const auto store = server::open_sqlite_job_store((dir / "jobs.sqlite").string());
        m_case.run(*store);
    }

  private:
    store_contract::Case m_case;
};

const bool registered = [] {
    for (const store_contract::Case& c : store_contract::cases())
        ::testing::RegisterTest("SqliteStoreContract", c.name, nullptr, nullptr, __FILE__, __LINE__,
                                [c]() -> ::testing::Test* { return new SqliteContract(c); });
    return true;
}();

// The SQLite store belongs to one process (the data folder's lock): opening it again means
// the earlier process is gone, so its leases are given back.
TEST(SqliteStore, OpeningGivesBackTheLeasesOfTheProcessBefore) {
    const std::filesystem::path dir = std::filesystem::path(MIST_TEST_OUTPUT_DIR) / "sqlite_reopen";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "jobs.sqlite").string();
    int64_t id = 0;
    {
        const auto store = server::open_sqlite_job_store(path);
        server::JobRecord j;
        j.spec = {{"a", 1}};
        bool existed = false;
        id = store->insert(j, {{{"u", 0}}}, existed).id;
        server::WorkerInfo w;
        w.name = "w";
        ASSERT_TRUE(store->claim(w, 3600, 3));
        EXPECT_EQ(store->unit_counts(id).leased, 1);
    }
    const auto store = server::open_sqlite_job_store(path);
    EXPECT_EQ(store->unit_counts(id).queued, 1);
    EXPECT_EQ(store->unit_counts(id).leased, 0);
}

}  // namespace
}  // namespace mist::test
