#pragma once
// The queue of job ids waiting for a worker: priority first, then submission order. The store
// holds the jobs; the queue only orders them, so after a restart it is rebuilt from the store.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <set>
#include <utility>

namespace mist::server {

class JobQueue {
  public:
    virtual ~JobQueue() = default;
    /// Returns false when the queue is full (the caller answers 429).
    virtual bool push(int64_t id, int priority) = 0;
    /// Waits for a job; nullopt once close() was called.
    virtual std::optional<int64_t> pop() = 0;
    /// Removes a waiting job (cancel, delete); false if it is not waiting.
    virtual bool remove(int64_t id) = 0;
    virtual size_t size() = 0;
    virtual size_t capacity() const = 0;
    /// Wakes every waiting pop() with nullopt.
    virtual void close() = 0;
};

class InMemoryJobQueue final : public JobQueue {
  public:
    explicit InMemoryJobQueue(size_t capacity) : m_capacity(capacity) {}

    bool push(int64_t id, int priority) override {
        {
            std::lock_guard lock(m_mutex);
            if (m_items.size() >= m_capacity) return false;
            m_items.insert({-priority, id});
        }
        m_ready.notify_one();
        return true;
    }
    /// Restores work after a restart even past the capacity (accepted work is never dropped).
    void push_unbounded(int64_t id, int priority) {
        {
            std::lock_guard lock(m_mutex);
            m_items.insert({-priority, id});
        }
        m_ready.notify_one();
    }
    std::optional<int64_t> pop() override {
        std::unique_lock lock(m_mutex);
        m_ready.wait(lock, [&] { return m_closed || !m_items.empty(); });
        if (m_closed) return std::nullopt;
        const auto first = m_items.begin();
        const int64_t id = first->second;
        m_items.erase(first);
        return id;
    }
    bool remove(int64_t id) override {
        std::lock_guard lock(m_mutex);
        for (auto it = m_items.begin(); it != m_items.end(); ++it)
            if (it->second == id) return m_items.erase(it), true;
        return false;
    }
    size_t size() override {
        std::lock_guard lock(m_mutex);
        return m_items.size();
    }
    size_t capacity() const override { return m_capacity; }
    void close() override {
        {
            std::lock_guard lock(m_mutex);
            m_closed = true;
        }
        m_ready.notify_all();
    }

  private:
    std::mutex m_mutex;
    std::condition_variable m_ready;
    std::set<std::pair<int, int64_t>> m_items;  ///< (-priority, id): highest priority, oldest first
    size_t m_capacity;
    bool m_closed = false;
};

}  // namespace mist::server
