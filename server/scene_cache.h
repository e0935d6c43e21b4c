#pragma once
// Built Embree scenes by content hash, so repeated jobs on one scene skip parsing and the BVH
// build. Least recently used entries go first; a Scene is immutable and shared.
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "renderer/scene/scene.h"

namespace mist::server {

class SceneCache {
  public:
    explicit SceneCache(size_t capacity) : m_capacity(capacity) {}

    /// FNV-1a 64 of the canonical scene text (nlohmann dumps object keys sorted).
    static uint64_t content_hash(const std::string& canonical_text);

    /// The scene for `key`, built with `build` on a miss. `hit` tells which happened.
    template <typename Build>
    std::shared_ptr<const Scene> get_or_build(uint64_t key, Build&& build, bool& hit) {
        {
            std::lock_guard lock(m_mutex);
            for (auto it = m_entries.begin(); it != m_entries.end(); ++it) {
                if (it->key == key) {
                    m_entries.splice(m_entries.begin(), m_entries, it);
                    hit = true;
                    return it->scene;
                }
            }
        }
        hit = false;
        std::shared_ptr<const Scene> scene = build();  // outside the lock: builds take time
        std::lock_guard lock(m_mutex);
        m_entries.push_front({key, scene});
        while (m_entries.size() > m_capacity) m_entries.pop_back();
        return scene;
    }

  private:
    struct Entry {
        uint64_t key;
        std::shared_ptr<const Scene> scene;
    };
    std::mutex m_mutex;
    std::list<Entry> m_entries;
    size_t m_capacity;
};

}  // namespace mist::server
