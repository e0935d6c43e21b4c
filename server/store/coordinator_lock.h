#pragma once
// Which `mist serve` of a farm coordinates (merges units, writes images, finishes jobs): the one
// that holds a PostgreSQL session advisory lock. The others are standbys that try for it every
// coordinator round; when the holder dies its session ends, the server frees the lock, and a
// standby takes over within a round. The lock lives on its own connection, so that the store's
// reconnects never drop it by accident.
#include <memory>
#include <mutex>
#include <string>

#include "server/store/pg_connection.h"

namespace mist::server {

class CoordinatorLock {
  public:
    explicit CoordinatorLock(std::string uri) : m_uri(std::move(uri)) {}

    /// Holds the lock after this call if it can: true when held. A lost connection loses the
    /// lock (the server released it); it is tried for again on the next call.
    bool try_hold();
    bool held();

  private:
    std::string m_uri;
    std::mutex m_mutex;
    PgConnection m_conn;
    bool m_held = false;
};

}  // namespace mist::server
