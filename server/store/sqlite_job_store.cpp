// SQLite job store: one table, WAL journal, synchronous=FULL so that a job answered with 202 is
// on disk (it survives kill -9 and power loss). AUTOINCREMENT keeps ids unique forever, even
// after deletes. One connection guarded by a mutex: the store is not on any hot path.
#include <mutex>

#include "server/store/job_store.h"
#include "server/store/sqlite_handle.h"

namespace mist::server {
namespace {

constexpr const char* kColumns =
    "id, name, status, priority, spec, idempotency_key, body_hash, created_at, started_at, "
    "finished_at, attempts, spp_done, spp_total, stats, error_code, error_message, kind";

JobRecord read_row(SqliteStatement& st) {
    JobRecord j;
    j.id = st.column_int(0);
    j.name = st.column_text(1);
    j.status = job_status_from_string(st.column_text(2)).value_or(JobStatus::Failed);
    j.priority = int(st.column_int(3));
    j.spec = nlohmann::json::parse(st.column_text(4), nullptr, false);
    j.idempotency_key = st.column_text(5);
    j.body_hash = st.column_text(6);
    j.created_at = st.column_double(7);
    j.started_at = st.column_double(8);
    j.finished_at = st.column_double(9);
    j.attempts = int(st.column_int(10));
    j.spp_done = st.column_int(11);
    j.spp_total = st.column_int(12);
    const std::string stats = st.column_text(13);
    j.stats = stats.empty() ? nlohmann::json() : nlohmann::json::parse(stats, nullptr, false);
    j.error_code = st.column_text(14);
    j.error_message = st.column_text(15);
    j.kind = st.column_text(16);
    return j;
}

class SqliteJobStore final : public JobStore {
  public:
    explicit SqliteJobStore(const std::string& path) {
        if (sqlite3_open_v2(path.c_str(), &m_db,
                            SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                            nullptr) != SQLITE_OK) {
            const std::string msg = m_db ? sqlite3_errmsg(m_db) : "out of memory";
            sqlite3_close(m_db);
            throw std::runtime_error("cannot open job store " + path + ": " + msg);
        }
        sqlite3_busy_timeout(m_db, 5000);
        // The file is opened lazily: a read-only or missing folder fails here, at the first
        // statement. Name the file, or the error reads "unable to open database file".
        try {
            set_up();
        } catch (const std::exception& e) {
            sqlite3_close(m_db);
            throw std::runtime_error("cannot open job store " + path + ": " + e.what());
        }
    }
    ~SqliteJobStore() override { sqlite3_close(m_db); }

    void set_up() {
        sqlite_exec(m_db, "PRAGMA journal_mode=WAL");
        sqlite_exec(m_db, "PRAGMA synchronous=FULL");
        sqlite_exec(m_db,
                    "CREATE TABLE IF NOT EXISTS jobs ("
                    " id INTEGER PRIMARY KEY AUTOINCREMENT,"
                    " name TEXT NOT NULL DEFAULT '',"
                    " status TEXT NOT NULL,"
                    " priority INTEGER NOT NULL DEFAULT 0,"
                    " spec TEXT NOT NULL,"
                    " idempotency_key TEXT,"
                    " body_hash TEXT NOT NULL DEFAULT '',"
                    " created_at REAL NOT NULL, started_at REAL NOT NULL DEFAULT 0,"
                    " finished_at REAL NOT NULL DEFAULT 0, attempts INTEGER NOT NULL DEFAULT 0,"
                    " spp_done INTEGER NOT NULL DEFAULT 0, spp_total INTEGER NOT NULL DEFAULT 0,"
                    " stats TEXT NOT NULL DEFAULT '', error_code TEXT NOT NULL DEFAULT '',"
                    " error_message TEXT NOT NULL DEFAULT '');"
                    "CREATE UNIQUE INDEX IF NOT EXISTS jobs_idempotency ON jobs(idempotency_key)"
                    " WHERE idempotency_key IS NOT NULL;"
                    "CREATE INDEX IF NOT EXISTS jobs_status ON jobs(status);"
                    "CREATE TABLE IF NOT EXISTS probe (x INTEGER)");
        migrate();
    }

    JobRecord insert(JobRecord job, bool& existed) override {
        std::lock_guard lock(m_mutex);
        existed = false;
        if (!job.idempotency_key.empty()) {
            SqliteStatement q(
                m_db, (std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?")
                          .c_str());
            q.bind(1, job.idempotency_key);
            if (q.step()) {
                existed = true;
                return read_row(q);
            }
        }
        SqliteStatement st(m_db,
                           "INSERT INTO jobs (name, status, priority, spec, idempotency_key, "
                           "body_hash, created_at,"
                           " spp_total, kind) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
        st.bind(1, job.name)
            .bind(2, std::string(to_string(job.status)))
            .bind(3, int64_t(job.priority));
        st.bind(4, job.spec.dump())
            .bind(6, job.body_hash)
            .bind(7, job.created_at)
            .bind(8, job.spp_total);
        st.bind(9, job.kind);
        if (job.idempotency_key.empty())
            st.bind_null(5);
        else
            st.bind(5, job.idempotency_key);
        st.step();
        job.id = sqlite3_last_insert_rowid(m_db);
        return job;
    }

    std::optional<JobRecord> get(int64_t id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?").c_str());
        q.bind(1, id);
        if (!q.step()) return std::nullopt;
        return read_row(q);
    }

    std::optional<JobRecord> find_by_idempotency_key(const std::string& key) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(
            m_db,
            (std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?").c_str());
        q.bind(1, key);
        if (!q.step()) return std::nullopt;
        return read_row(q);
    }

    std::vector<JobRecord> list(const JobListQuery& query) override {
        std::lock_guard lock(m_mutex);
        std::string sql =
            std::string("SELECT ") + kColumns + " FROM jobs WHERE id < ? AND kind = ?";
        if (query.status) sql += " AND status = ?";
        sql += " ORDER BY id DESC LIMIT ?";
        SqliteStatement q(m_db, sql.c_str());
        int i = 1;
        q.bind(i++, query.before_id > 0 ? query.before_id : INT64_MAX);
        q.bind(i++, query.kind);
        if (query.status) q.bind(i++, std::string(to_string(*query.status)));
        q.bind(i++, int64_t(query.limit));
        std::vector<JobRecord> out;
        while (q.step()) out.push_back(read_row(q));
        return out;
    }

    void update(const JobRecord& j) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement st(
            m_db,
            "UPDATE jobs SET status = ?, started_at = ?, finished_at = ?, attempts = ?,"
            " spp_done = ?, spp_total = ?, stats = ?, error_code = ?, error_message = ? WHERE id = "
            "?");
        st.bind(1, std::string(to_string(j.status))).bind(2, j.started_at).bind(3, j.finished_at);
        st.bind(4, int64_t(j.attempts)).bind(5, j.spp_done).bind(6, j.spp_total);
        st.bind(7, j.stats.is_null() ? std::string() : j.stats.dump());
        st.bind(8, j.error_code).bind(9, j.error_message).bind(10, j.id);
        st.step();
    }

    bool remove(int64_t id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement st(m_db, "DELETE FROM jobs WHERE id = ?");
        st.bind(1, id);
        st.step();
        return sqlite3_changes(m_db) > 0;
    }

    std::vector<JobRecord> unfinished() override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db, (std::string("SELECT ") + kColumns +
                                 " FROM jobs WHERE status IN ('queued', 'running') ORDER BY id")
                                    .c_str());
        std::vector<JobRecord> out;
        while (q.step()) out.push_back(read_row(q));
        return out;
    }

    bool writable() override {
        std::lock_guard lock(m_mutex);
        try {
            sqlite_exec(m_db,
                        "BEGIN IMMEDIATE; DELETE FROM probe; INSERT INTO probe VALUES (1); COMMIT");
            return true;
        } catch (const std::exception&) {
            sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
            return false;
        }
    }

  private:
    /// The kind column came with comparisons; it is added to new and older databases alike
    /// (the jobs of an older one are all renders).
    void migrate() {
        bool has_kind = false;
        {
            SqliteStatement q(m_db, "PRAGMA table_info(jobs)");
            while (q.step()) has_kind = has_kind || q.column_text(1) == "kind";
        }
        if (!has_kind)
            sqlite_exec(m_db, "ALTER TABLE jobs ADD COLUMN kind TEXT NOT NULL DEFAULT 'render'");
    }

    std::mutex m_mutex;
    sqlite3* m_db = nullptr;
};

}  // namespace

std::unique_ptr<JobStore> open_sqlite_job_store(const std::string& path) {
    return std::make_unique<SqliteJobStore>(path);
}

}  // namespace mist::server
