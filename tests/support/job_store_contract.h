#pragma once
// What every JobStore promises about work units (claim order, leases, fencing, retries, the
// blocklist, workers) and jobs' files, as plain functions over a fresh, empty store: each store's
// test binary runs them against its backend (SQLite in the fast tests, PostgreSQL in the farm
// tests).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/store/job_store.h"

namespace mist::test::store_contract {

using StoreFactory = std::function<std::unique_ptr<server::JobStore>()>;

struct Case {
    const char* name;
    void (*run)(server::JobStore& store);
};

/// Every contract case; each runs on a fresh store from the factory.
const std::vector<Case>& cases();

}  // namespace mist::test::store_contract
