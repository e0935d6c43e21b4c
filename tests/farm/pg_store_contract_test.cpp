// The store contract (tests/support/job_store_contract.h) against the PostgreSQL store on a real
// server: one server for the suite, its tables dropped before each case. Then what only a
// shared store has: many workers claiming at once take each unit once.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "server/store/pg_connection.h"
#include "tests/farm/support/pg_server.h"
#include "tests/support/job_store_contract.h"

namespace mist::test {
namespace {

PgServer& shared_server() {
    // Destroyed when the test process exits, which stops the server and removes its folder.
    static PgServer server;
    static const bool started = (server.start(), true);
    (void)started;
    return server;
}

/// A store on an empty database: the tables of the case before are dropped.
std::unique_ptr<server::JobStore> fresh_pg_store() {
    PgServer& pg = shared_server();
    server::PgConnection c = server::PgConnection::connect(pg.uri(), 5);
    c.exec(
        "DROP TABLE IF EXISTS mist_jobs, mist_units, mist_workers, mist_job_workers, mist_files,"
        " mist_probe, mist_schema");
    return server::open_pg_job_store(pg.uri());
}

class PgContract : public ::testing::Test {
  public:
    explicit PgContract(const store_contract::Case& c) : m_case(c) {}
    void TestBody() override {
        const auto store = fresh_pg_store();
        m_case.run(*store);
    }

  private:
    store_contract::Case m_case;
};

const bool registered = [] {
    for (const store_contract::Case& c : store_contract::cases())
        ::testing::RegisterTest("PgStoreContract", c.name, nullptr, nullptr, __FILE__, __LINE__,
                                [c]() -> ::testing::Test* { return new PgContract(c); });
    return true;
}();

// Eight workers, each with its own connection, claim and commit 400 units as fast as they can:
// FOR UPDATE SKIP LOCKED hands each unit to one of them, every commit is accepted once.
TEST(PgStore, ConcurrentClaimsTakeEachUnitExactlyOnce) {
    fresh_pg_store();
    const auto submit = server::open_pg_job_store(shared_server().uri());
    server::JobRecord job;
    job.spec = {{"a", 1}};
    std::vector<nlohmann::json> units(400, nlohmann::json{{"u", 1}});
    bool existed = false;
    const int64_t id = submit->insert(job, units, existed).id;
    std::mutex mutex;
    std::multiset<int> taken;
    std::atomic<int> refused{0};
    std::vector<std::thread> workers;
    for (int w = 0; w < 8; ++w)
        workers.emplace_back([&, w] {
            const auto store = server::open_pg_job_store(shared_server().uri());
            server::WorkerInfo info;
            info.name = "w" + std::to_string(w);
            while (std::optional<server::ClaimedUnit> c = store->claim(info, 30, 3)) {
                server::UnitOutput out;
                out.unit = c->lease.unit;
                out.film = "f";
                if (!store->commit(c->lease, out)) refused++;
                std::lock_guard lock(mutex);
                taken.insert(c->lease.unit);
            }
        });
    for (std::thread& t : workers) t.join();
    EXPECT_EQ(taken.size(), 400u);
    EXPECT_EQ(std::set<int>(taken.begin(), taken.end()).size(), 400u) << "a unit claimed twice";
    EXPECT_EQ(refused.load(), 0);
    EXPECT_EQ(submit->unit_counts(id).done, 400);
}

// The server going down between two calls: the store reconnects on the next one; while it is
// down, calls fail with StoreUnavailable (the HTTP layer's 503), not a crash.
TEST(PgStore, ARestartedServerIsReconnectedToAndADownOneIsUnavailable) {
    auto store = fresh_pg_store();
    server::JobRecord job;
    job.spec = {{"a", 1}};
    bool existed = false;
    const int64_t id = store->insert(job, {{{"u", 0}}}, existed).id;
    shared_server().restart_immediate();
    ASSERT_TRUE(store->get(id)) << "not reconnected after a restart";
    shared_server().stop();
    EXPECT_THROW(store->get(id), server::StoreUnavailable);
    EXPECT_FALSE(store->writable());
    shared_server().start();
    EXPECT_TRUE(store->get(id));
    EXPECT_TRUE(store->writable());
}

}  // namespace
}  // namespace mist::test
