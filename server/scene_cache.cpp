#include "server/scene_cache.h"

namespace mist::server {

uint64_t SceneCache::content_hash(const std::string& text) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h ^ text.size();
}

}  // namespace mist::server
