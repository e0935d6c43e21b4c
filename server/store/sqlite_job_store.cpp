// SQLite job store: jobs, their work units and the workers, WAL journal, synchronous=FULL so
// that a job answered with 202 is on disk (it survives kill -9 and power loss). AUTOINCREMENT
// keeps ids unique forever, even after deletes. One connection guarded by a mutex: a unit is
// seconds of work, so the store sees a few statements a second, far from any hot path.
#include <chrono>
#include <mutex>

#include "server/store/job_store.h"
#include "server/store/sqlite_handle.h"

namespace mist::server {
namespace {

constexpr const char* kColumns =
    "id, name, status, priority, spec, idempotency_key, body_hash, created_at, started_at, "
    "finished_at, attempts, spp_done, spp_total, stats, error_code, error_message, kind, "
    "units_done, units_total, build, pixels";

constexpr int kBlocklistFailures = 2;  // failures of one worker on one job that keep it off

double now_seconds() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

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
    j.units_done = st.column_int(17);
    j.units_total = st.column_int(18);
    j.build = st.column_text(19);
    j.pixels = st.column_int(20);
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
                    "CREATE TABLE IF NOT EXISTS probe (x INTEGER);"
                    // A unit's row holds its lease (attempt, worker, expiry) and, once done,
                    // its output; (job_id, unit) is the key, so a unit has one result.
                    "CREATE TABLE IF NOT EXISTS units ("
                    " job_id INTEGER NOT NULL, unit INTEGER NOT NULL, spec TEXT NOT NULL,"
                    " state TEXT NOT NULL DEFAULT 'queued', attempt INTEGER NOT NULL DEFAULT 0,"
                    " worker TEXT NOT NULL DEFAULT '', lease_expires REAL NOT NULL DEFAULT 0,"
                    " film BLOB, stats TEXT NOT NULL DEFAULT '', seconds REAL NOT NULL DEFAULT 0,"
                    " samples INTEGER NOT NULL DEFAULT 0,"
                    " error_code TEXT NOT NULL DEFAULT '', error_message TEXT NOT NULL DEFAULT '',"
                    " PRIMARY KEY (job_id, unit));"
                    "CREATE INDEX IF NOT EXISTS units_state ON units(state, job_id);"
                    "CREATE TABLE IF NOT EXISTS workers ("
                    " name TEXT PRIMARY KEY, host TEXT NOT NULL, threads INTEGER NOT NULL,"
                    " version TEXT NOT NULL, build TEXT NOT NULL, current TEXT NOT NULL,"
                    " started_at REAL NOT NULL, last_seen REAL NOT NULL,"
                    " units_done INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0,"
                    " lease_expirations INTEGER NOT NULL DEFAULT 0,"
                    " commits_refused INTEGER NOT NULL DEFAULT 0,"
                    " leases_lost INTEGER NOT NULL DEFAULT 0);"
                    "CREATE TABLE IF NOT EXISTS job_workers ("
                    " job_id INTEGER NOT NULL, worker TEXT NOT NULL,"
                    " units_done INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0,"
                    " PRIMARY KEY (job_id, worker));"
                    // An embedded server keeps its jobs' files in the data folder, where they
                    // are written atomically in place (server/jobs/job_files.h); the table
                    // gives the store interface one meaning on both backends.
                    "CREATE TABLE IF NOT EXISTS files ("
                    " job_id INTEGER NOT NULL, name TEXT NOT NULL, data BLOB NOT NULL,"
                    " PRIMARY KEY (job_id, name))");
        migrate();
        // This process holds the data folder's lock: every lease in the file was an earlier
        // process's, and that process is gone.
        sqlite_exec(m_db,
                    "UPDATE units SET state = 'queued', worker = '', lease_expires = 0"
                    " WHERE state = 'leased'");
    }

    JobRecord insert(JobRecord job, const std::vector<nlohmann::json>& units,
                     bool& existed) override {
        std::lock_guard lock(m_mutex);
        existed = false;
        Transaction txn(m_db);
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
        job.units_total = int64_t(units.size());
        SqliteStatement st(m_db,
                           "INSERT INTO jobs (name, status, priority, spec, idempotency_key, "
                           "body_hash, created_at,"
                           " spp_total, kind, units_total, pixels)"
                           " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        st.bind(1, job.name)
            .bind(2, std::string(to_string(job.status)))
            .bind(3, int64_t(job.priority));
        st.bind(4, job.spec.dump())
            .bind(6, job.body_hash)
            .bind(7, job.created_at)
            .bind(8, job.spp_total);
        st.bind(9, job.kind).bind(10, job.units_total).bind(11, job.pixels);
        if (job.idempotency_key.empty())
            st.bind_null(5);
        else
            st.bind(5, job.idempotency_key);
        st.step();
        job.id = sqlite3_last_insert_rowid(m_db);
        SqliteStatement u(m_db, "INSERT INTO units (job_id, unit, spec) VALUES (?, ?, ?)");
        for (size_t i = 0; i < units.size(); ++i) {
            u.reset();
            u.bind(1, job.id).bind(2, int64_t(i)).bind(3, units[i].dump());
            u.step();
        }
        txn.commit();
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
            " spp_done = ?, spp_total = ?, stats = ?, error_code = ?, error_message = ?,"
            " units_done = ? WHERE id = ?");
        st.bind(1, std::string(to_string(j.status))).bind(2, j.started_at).bind(3, j.finished_at);
        st.bind(4, int64_t(j.attempts)).bind(5, j.spp_done).bind(6, j.spp_total);
        st.bind(7, j.stats.is_null() ? std::string() : j.stats.dump());
        st.bind(8, j.error_code).bind(9, j.error_message).bind(10, j.units_done).bind(11, j.id);
        st.step();
    }

    bool remove(int64_t id) override {
        std::lock_guard lock(m_mutex);
        Transaction txn(m_db);
        for (const char* sql :
             {"DELETE FROM units WHERE job_id = ?", "DELETE FROM job_workers WHERE job_id = ?",
              "DELETE FROM files WHERE job_id = ?"}) {
            SqliteStatement st(m_db, sql);
            st.bind(1, id);
            st.step();
        }
        SqliteStatement st(m_db, "DELETE FROM jobs WHERE id = ?");
        st.bind(1, id);
        st.step();
        const bool removed = sqlite3_changes(m_db) > 0;
        txn.commit();
        return removed;
    }

    std::vector<int64_t> job_ids(JobStatus status) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db, "SELECT id FROM jobs WHERE status = ? ORDER BY id");
        q.bind(1, std::string(to_string(status)));
        std::vector<int64_t> out;
        while (q.step()) out.push_back(q.column_int(0));
        return out;
    }

    int64_t count_jobs(JobStatus status) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db, "SELECT COUNT(*) FROM jobs WHERE status = ?");
        q.bind(1, std::string(to_string(status)));
        return q.step() ? q.column_int(0) : 0;
    }

    std::optional<ClaimedUnit> claim(const WorkerInfo& worker, double lease_seconds,
                                     int max_attempts) override {
        std::lock_guard lock(m_mutex);
        Transaction txn(m_db);
        const double now = now_seconds();
        for (;;) {
            SqliteStatement q(
                m_db,
                "SELECT u.job_id, u.unit, u.attempt, u.state, u.spec FROM units u"
                " JOIN jobs j ON j.id = u.job_id"
                " WHERE j.status IN ('queued', 'running') AND (j.build = '' OR j.build = ?)"
                " AND (j.kind = 'render' OR ? = 1)"
                " AND (u.state = 'queued' OR (u.state = 'leased' AND u.lease_expires < ?))"
                " AND NOT EXISTS (SELECT 1 FROM job_workers w WHERE w.job_id = u.job_id"
                "   AND w.worker = ? AND w.failures >= ?)"
                " ORDER BY j.priority DESC, j.id, u.unit LIMIT 1");
            q.bind(1, worker.build).bind(2, int64_t(worker.comparisons ? 1 : 0)).bind(3, now);
            q.bind(4, worker.name).bind(5, int64_t(kBlocklistFailures));
            if (!q.step()) {
                txn.commit();
                return std::nullopt;
            }
            ClaimedUnit c;
            c.lease.job_id = q.column_int(0);
            c.lease.unit = int(q.column_int(1));
            const int attempt = int(q.column_int(2));
            c.took_expired = q.column_text(3) == "leased";
            c.unit = nlohmann::json::parse(q.column_text(4), nullptr, false);
            if (c.took_expired && attempt >= max_attempts) {
                SqliteStatement f(m_db,
                                  "UPDATE units SET state = 'failed', error_code = 'unit_lost',"
                                  " error_message = ? WHERE job_id = ? AND unit = ?");
                f.bind(1, "unit " + std::to_string(c.lease.unit) + ": its lease expired " +
                              std::to_string(attempt) +
                              " times (the worker rendering it stopped answering each time)");
                f.bind(2, c.lease.job_id).bind(3, int64_t(c.lease.unit));
                f.step();
                continue;
            }
            c.lease.attempt = attempt + 1;
            c.lease.worker = worker.name;
            SqliteStatement u(m_db,
                              "UPDATE units SET state = 'leased', attempt = ?, worker = ?,"
                              " lease_expires = ? WHERE job_id = ? AND unit = ?");
            u.bind(1, int64_t(c.lease.attempt)).bind(2, worker.name).bind(3, now + lease_seconds);
            u.bind(4, c.lease.job_id).bind(5, int64_t(c.lease.unit));
            u.step();
            SqliteStatement j(
                m_db,
                "UPDATE jobs SET status = 'running', started_at = ?,"
                " attempts = attempts + 1, spp_done = 0 WHERE id = ? AND status = 'queued'");
            j.bind(1, now).bind(2, c.lease.job_id);
            j.step();
            c.started_job = sqlite3_changes(m_db) > 0;
            SqliteStatement b(m_db, "UPDATE jobs SET build = ? WHERE id = ? AND build = ''");
            b.bind(1, worker.build).bind(2, c.lease.job_id);
            b.step();
            SqliteStatement r(
                m_db, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?").c_str());
            r.bind(1, c.lease.job_id);
            if (!r.step()) throw std::runtime_error("claim: the job vanished");
            c.job = read_row(r);
            txn.commit();
            return c;
        }
    }

    LeaseState heartbeat(const UnitLease& lease, double lease_seconds) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT u.state, u.attempt, j.status FROM units u JOIN jobs j ON"
                          " j.id = u.job_id WHERE u.job_id = ? AND u.unit = ?");
        q.bind(1, lease.job_id).bind(2, int64_t(lease.unit));
        if (!q.step()) return LeaseState::Canceled;  // the job was deleted
        if (q.column_text(0) != "leased" || int(q.column_int(1)) != lease.attempt)
            return LeaseState::Lost;
        const std::optional<JobStatus> status = job_status_from_string(q.column_text(2));
        if (!status || is_finished(*status)) return LeaseState::Canceled;
        SqliteStatement u(m_db,
                          "UPDATE units SET lease_expires = ? WHERE job_id = ? AND unit = ?"
                          " AND attempt = ? AND state = 'leased'");
        u.bind(1, now_seconds() + lease_seconds).bind(2, lease.job_id);
        u.bind(3, int64_t(lease.unit)).bind(4, int64_t(lease.attempt));
        u.step();
        return sqlite3_changes(m_db) > 0 ? LeaseState::Held : LeaseState::Lost;
    }

    bool commit(const UnitLease& lease, const UnitOutput& out) override {
        std::lock_guard lock(m_mutex);
        Transaction txn(m_db);
        SqliteStatement u(m_db,
                          "UPDATE units SET state = 'done', film = ?, stats = ?, seconds = ?,"
                          " samples = ?, lease_expires = 0 WHERE job_id = ? AND unit = ?"
                          " AND attempt = ? AND state = 'leased'");
        u.bind_blob(1, out.film).bind(2, out.stats.dump()).bind(3, out.seconds);
        u.bind(4, out.samples).bind(5, lease.job_id).bind(6, int64_t(lease.unit));
        u.bind(7, int64_t(lease.attempt));
        u.step();
        if (sqlite3_changes(m_db) == 0) return false;  // the transaction rolls back
        count_job_worker(lease, 1, 0);
        txn.commit();
        return true;
    }

    void fail_unit(const UnitLease& lease, const std::string& code, const std::string& message,
                   bool permanent, int max_attempts) override {
        std::lock_guard lock(m_mutex);
        Transaction txn(m_db);
        const bool final = permanent || lease.attempt >= max_attempts;
        SqliteStatement u(m_db,
                          "UPDATE units SET state = ?, worker = '', lease_expires = 0,"
                          " error_code = ?, error_message = ? WHERE job_id = ? AND unit = ?"
                          " AND attempt = ? AND state = 'leased'");
        u.bind(1, std::string(final ? "failed" : "queued")).bind(2, code).bind(3, message);
        u.bind(4, lease.job_id).bind(5, int64_t(lease.unit)).bind(6, int64_t(lease.attempt));
        u.step();
        if (sqlite3_changes(m_db) == 0) return;
        count_job_worker(lease, 0, 1);
        txn.commit();
    }

    void release_unit(const UnitLease& lease) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement u(m_db,
                          "UPDATE units SET state = 'queued', attempt = attempt - 1, worker = '',"
                          " lease_expires = 0 WHERE job_id = ? AND unit = ? AND attempt = ?"
                          " AND state = 'leased'");
        u.bind(1, lease.job_id).bind(2, int64_t(lease.unit)).bind(3, int64_t(lease.attempt));
        u.step();
    }

    UnitCounts unit_counts(int64_t job_id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT state, COUNT(*), SUM(seconds), SUM(samples) FROM units"
                          " WHERE job_id = ?"
                          " GROUP BY state");
        q.bind(1, job_id);
        return read_counts(q);
    }

    UnitCounts unit_totals() override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT u.state, COUNT(*), SUM(u.seconds), SUM(u.samples) FROM units u"
                          " JOIN jobs j"
                          " ON j.id = u.job_id WHERE j.status IN ('queued', 'running')"
                          " GROUP BY u.state");
        return read_counts(q);
    }

    std::optional<UnitOutput> unit_output(int64_t job_id, int unit) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT film, stats, seconds, samples FROM units WHERE job_id = ?"
                          " AND unit = ? AND state = 'done'");
        q.bind(1, job_id).bind(2, int64_t(unit));
        if (!q.step()) return std::nullopt;
        UnitOutput out;
        out.unit = unit;
        out.film = q.column_text(0);
        out.stats = nlohmann::json::parse(q.column_text(1), nullptr, false);
        out.seconds = q.column_double(2);
        out.samples = q.column_int(3);
        return out;
    }

    std::optional<UnitFailure> unit_failure(int64_t job_id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT unit, error_code, error_message FROM units WHERE job_id = ?"
                          " AND state = 'failed' ORDER BY unit LIMIT 1");
        q.bind(1, job_id);
        if (!q.step()) return std::nullopt;
        return UnitFailure{int(q.column_int(0)), q.column_text(1), q.column_text(2)};
    }

    void remove_units(int64_t job_id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement st(m_db, "DELETE FROM units WHERE job_id = ?");
        st.bind(1, job_id);
        st.step();
    }

    void put_files(int64_t job_id, const std::vector<JobFile>& files) override {
        std::lock_guard lock(m_mutex);
        Transaction txn(m_db);
        SqliteStatement job(m_db, "SELECT 1 FROM jobs WHERE id = ?");
        job.bind(1, job_id);
        if (!job.step()) return;
        SqliteStatement st(m_db,
                           "INSERT INTO files (job_id, name, data) VALUES (?, ?, ?)"
                           " ON CONFLICT (job_id, name) DO UPDATE SET data = excluded.data");
        for (const JobFile& f : files) {
            st.reset();
            st.bind(1, job_id).bind(2, f.name).bind_blob(3, f.data);
            st.step();
        }
        txn.commit();
    }

    std::optional<std::string> get_file(int64_t job_id, const std::string& name) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db, "SELECT data FROM files WHERE job_id = ? AND name = ?");
        q.bind(1, job_id).bind(2, name);
        if (!q.step()) return std::nullopt;
        return q.column_text(0);
    }

    void worker_seen(const WorkerInfo& w, const std::string& current,
                     const WorkerCounts& add) override {
        std::lock_guard lock(m_mutex);
        const double now = now_seconds();
        SqliteStatement st(
            m_db,
            "INSERT INTO workers (name, host, threads, version, build, current, started_at,"
            " last_seen, units_done, failures, lease_expirations, commits_refused, leases_lost)"
            " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"
            " ON CONFLICT (name) DO UPDATE SET host = excluded.host, threads = excluded.threads,"
            " version = excluded.version, build = excluded.build, current = excluded.current,"
            " last_seen = excluded.last_seen, units_done = units_done + excluded.units_done,"
            " failures = failures + excluded.failures,"
            " lease_expirations = lease_expirations + excluded.lease_expirations,"
            " commits_refused = commits_refused + excluded.commits_refused,"
            " leases_lost = leases_lost + excluded.leases_lost");
        st.bind(1, w.name).bind(2, w.host).bind(3, int64_t(w.threads)).bind(4, w.version);
        st.bind(5, w.build).bind(6, current).bind(7, now).bind(8, now);
        st.bind(9, add.units_done).bind(10, add.failures).bind(11, add.lease_expirations);
        st.bind(12, add.commits_refused).bind(13, add.leases_lost);
        st.step();
    }

    std::vector<WorkerRecord> workers() override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT name, host, threads, version, build, current, started_at,"
                          " last_seen, units_done, failures, lease_expirations, commits_refused,"
                          " leases_lost FROM workers ORDER BY name");
        std::vector<WorkerRecord> out;
        while (q.step()) {
            WorkerRecord r;
            r.info.name = q.column_text(0);
            r.info.host = q.column_text(1);
            r.info.threads = int(q.column_int(2));
            r.info.version = q.column_text(3);
            r.info.build = q.column_text(4);
            r.current = q.column_text(5);
            r.started_at = q.column_double(6);
            r.last_seen = q.column_double(7);
            r.counts.units_done = q.column_int(8);
            r.counts.failures = q.column_int(9);
            r.counts.lease_expirations = q.column_int(10);
            r.counts.commits_refused = q.column_int(11);
            r.counts.leases_lost = q.column_int(12);
            out.push_back(std::move(r));
        }
        return out;
    }

    std::vector<std::string> job_workers(int64_t job_id) override {
        std::lock_guard lock(m_mutex);
        SqliteStatement q(m_db,
                          "SELECT worker FROM job_workers WHERE job_id = ? AND units_done > 0"
                          " ORDER BY worker");
        q.bind(1, job_id);
        std::vector<std::string> out;
        while (q.step()) out.push_back(q.column_text(0));
        return out;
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
    /// BEGIN IMMEDIATE ... COMMIT; rolled back when left without commit() (an exception).
    class Transaction {
      public:
        explicit Transaction(sqlite3* db) : m_db(db) { sqlite_exec(db, "BEGIN IMMEDIATE"); }
        ~Transaction() {
            if (!m_done) sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
        }
        void commit() {
            sqlite_exec(m_db, "COMMIT");
            m_done = true;
        }

      private:
        sqlite3* m_db;
        bool m_done = false;
    };

    static UnitCounts read_counts(SqliteStatement& q) {
        UnitCounts c;
        while (q.step()) {
            const std::string state = q.column_text(0);
            const int64_t n = q.column_int(1);
            c.total += n;
            if (state == "queued") c.queued = n;
            if (state == "leased") c.leased = n;
            if (state == "failed") c.failed = n;
            if (state == "done") {
                c.done = n;
                c.seconds = q.column_double(2);
                c.samples = q.column_int(3);
            }
        }
        return c;
    }

    /// Per job and worker: units rendered (the job's worker names) and failures (the
    /// blocklist). Called inside the caller's transaction.
    void count_job_worker(const UnitLease& lease, int64_t done, int64_t failed) {
        SqliteStatement st(m_db,
                           "INSERT INTO job_workers (job_id, worker, units_done, failures)"
                           " VALUES (?, ?, ?, ?) ON CONFLICT (job_id, worker) DO UPDATE SET"
                           " units_done = units_done + excluded.units_done,"
                           " failures = failures + excluded.failures");
        st.bind(1, lease.job_id).bind(2, lease.worker).bind(3, done).bind(4, failed);
        st.step();
    }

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
        // Units came with the farm; an older database's unfinished jobs are planned again by
        // the service (they have units_total 0).
        bool has_units = false;
        {
            SqliteStatement q(m_db, "PRAGMA table_info(jobs)");
            while (q.step()) has_units = has_units || q.column_text(1) == "units_total";
        }
        if (!has_units)
            sqlite_exec(m_db,
                        "ALTER TABLE jobs ADD COLUMN units_done INTEGER NOT NULL DEFAULT 0;"
                        "ALTER TABLE jobs ADD COLUMN units_total INTEGER NOT NULL DEFAULT 0;"
                        "ALTER TABLE jobs ADD COLUMN build TEXT NOT NULL DEFAULT '';"
                        "ALTER TABLE jobs ADD COLUMN pixels INTEGER NOT NULL DEFAULT 0");
    }

    std::mutex m_mutex;
    sqlite3* m_db = nullptr;
};

}  // namespace

std::unique_ptr<JobStore> open_sqlite_job_store(const std::string& path) {
    return std::make_unique<SqliteJobStore>(path);
}

}  // namespace mist::server
