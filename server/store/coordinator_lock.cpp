#include "server/store/coordinator_lock.h"

#include <spdlog/spdlog.h>

namespace mist::server {
namespace {

constexpr int64_t kCoordinatorLockKey = 0x6d697374'00000002;  // "mist", 2

}  // namespace

bool CoordinatorLock::try_hold() {
    std::lock_guard lock(m_mutex);
    try {
        if (m_held) {
            // Still ours while the session lives: a cheap statement tells.
            m_conn.exec("SELECT 1");
            return true;
        }
        if (!m_conn.ok()) m_conn = connect_farm_session(m_uri, 5);
        const PgResult r =
            m_conn.exec_params("SELECT pg_try_advisory_lock($1)", {kCoordinatorLockKey});
        m_held = r.text(0, 0) == "t";
        if (m_held) spdlog::info("coordinator: this server coordinates the farm now");
        return m_held;
    } catch (const PgError& e) {
        if (m_held) spdlog::warn("coordinator: lost the coordinator lock: {}", e.what());
        m_held = false;
        m_conn = PgConnection();
        return false;
    }
}

bool CoordinatorLock::held() {
    std::lock_guard lock(m_mutex);
    return m_held;
}

}  // namespace mist::server
