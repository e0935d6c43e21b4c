// The farm's job store on a PostgreSQL server: the same tables as the embedded store (mist_
// prefixed, so that a database can hold other things), shared by `mist serve` coordinators and
// `mist worker` processes on any host. Leases are timed by the database's clock, never a
// worker's, so hosts whose clocks disagree still agree on which lease expired. A claim is one
// transaction that locks the unit it takes with FOR UPDATE SKIP LOCKED, so workers claiming at
// once take different units without waiting on each other; a commit is fenced by the attempt.
#include <spdlog/spdlog.h>

#include <mutex>

#include "server/store/job_store.h"
#include "server/store/pg_connection.h"

namespace mist::server {
namespace {

constexpr const char* kNow = "extract(epoch from clock_timestamp())";
constexpr int kBlocklistFailures = 2;  // as the embedded store
constexpr double kConnectTimeoutSeconds = 5;
// Held while the schema is created: CREATE TABLE IF NOT EXISTS run by two processes at once can
// still collide in the catalog.
constexpr int64_t kSchemaLockKey = 0x6d697374'00000001;  // "mist", 1
constexpr int kSchemaVersion = 1;

constexpr const char* kColumns =
    "id, name, status, priority, spec, COALESCE(idempotency_key, ''::bytea), body_hash, created_at,"
    " started_at, finished_at, attempts, spp_done, spp_total, stats, error_code, error_message,"
    " kind, units_done, units_total, build, pixels";

JobRecord read_job(const PgResult& r, int row) {
    JobRecord j;
    j.id = r.int64(row, 0);
    j.name = r.text(row, 1);
    j.status = job_status_from_string(r.text(row, 2)).value_or(JobStatus::Failed);
    j.priority = int(r.int64(row, 3));
    j.spec = nlohmann::json::parse(r.text(row, 4), nullptr, false);
    j.idempotency_key = r.bytes(row, 5);
    j.body_hash = r.text(row, 6);
    j.created_at = r.float64(row, 7);
    j.started_at = r.float64(row, 8);
    j.finished_at = r.float64(row, 9);
    j.attempts = int(r.int64(row, 10));
    j.spp_done = r.int64(row, 11);
    j.spp_total = r.int64(row, 12);
    const std::string stats = r.text(row, 13);
    j.stats = stats.empty() ? nlohmann::json() : nlohmann::json::parse(stats, nullptr, false);
    j.error_code = r.text(row, 14);
    j.error_message = r.text(row, 15);
    j.kind = r.text(row, 16);
    j.units_done = r.int64(row, 17);
    j.units_total = r.int64(row, 18);
    j.build = r.text(row, 19);
    j.pixels = r.int64(row, 20);
    return j;
}

UnitCounts read_counts(const PgResult& r) {
    UnitCounts c;
    for (int i = 0; i < r.rows(); ++i) {
        const std::string state = r.text(i, 0);
        const int64_t n = r.int64(i, 1);
        c.total += n;
        if (state == "queued") c.queued = n;
        if (state == "leased") c.leased = n;
        if (state == "failed") c.failed = n;
        if (state == "done") {
            c.done = n;
            c.seconds = r.is_null(i, 2) ? 0 : r.float64(i, 2);
            c.samples = r.is_null(i, 3) ? 0 : r.int64(i, 3);
        }
    }
    return c;
}

class PgJobStore final : public JobStore {
  public:
    explicit PgJobStore(std::string uri) : m_uri(std::move(uri)) {
        m_conn = connect_farm_session(m_uri, kConnectTimeoutSeconds);
        create_schema();
    }

    JobRecord insert(JobRecord job, const std::vector<nlohmann::json>& units,
                     bool& existed) override {
        return run([&](PgConnection& c) {
            return with_transaction(c, [&](PgConnection& c) {
                existed = false;
                if (!job.idempotency_key.empty()) {
                    const PgResult r =
                        c.exec_params(std::string("SELECT ") + kColumns +
                                          " FROM mist_jobs WHERE idempotency_key = $1",
                                      {PgParam::bytes(job.idempotency_key)});
                    if (r.rows() > 0) {
                        existed = true;
                        return read_job(r, 0);
                    }
                }
                job.units_total = int64_t(units.size());
                const PgResult r = c.exec_params(
                    "INSERT INTO mist_jobs (name, status, priority, spec, idempotency_key,"
                    " body_hash, created_at, spp_total, kind, units_total, pixels)"
                    " VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11) RETURNING id",
                    {job.name, std::string(to_string(job.status)), job.priority, job.spec.dump(),
                     job.idempotency_key.empty() ? PgParam(nullptr)
                                                 : PgParam::bytes(job.idempotency_key),
                     job.body_hash, job.created_at, job.spp_total, job.kind, job.units_total,
                     job.pixels});
                job.id = r.int64(0, 0);
                nlohmann::json list = nlohmann::json::array();
                for (const nlohmann::json& u : units) list.push_back(u.dump());
                c.exec_params(
                    "INSERT INTO mist_units (job_id, unit, spec) SELECT $1, t.ord - 1, t.spec"
                    " FROM jsonb_array_elements_text($2::jsonb) WITH ORDINALITY AS t(spec, ord)",
                    {job.id, list.dump()});
                return job;
            });
        });
    }

    std::optional<JobRecord> get(int64_t id) override {
        return run([&](PgConnection& c) -> std::optional<JobRecord> {
            const PgResult r = c.exec_params(
                std::string("SELECT ") + kColumns + " FROM mist_jobs WHERE id = $1", {id});
            if (r.rows() == 0) return std::nullopt;
            return read_job(r, 0);
        });
    }

    std::optional<JobRecord> find_by_idempotency_key(const std::string& key) override {
        return run([&](PgConnection& c) -> std::optional<JobRecord> {
            const PgResult r = c.exec_params(
                std::string("SELECT ") + kColumns + " FROM mist_jobs WHERE idempotency_key = $1",
                {PgParam::bytes(key)});
            if (r.rows() == 0) return std::nullopt;
            return read_job(r, 0);
        });
    }

    std::vector<JobRecord> list(const JobListQuery& q) override {
        return run([&](PgConnection& c) {
            std::string sql =
                std::string("SELECT ") + kColumns + " FROM mist_jobs WHERE id < $1 AND kind = $2";
            std::vector<PgParam> params = {q.before_id > 0 ? q.before_id : INT64_MAX, q.kind};
            if (q.status) {
                sql += " AND status = $4";
            }
            sql += " ORDER BY id DESC LIMIT $3";
            params.push_back(int64_t(q.limit));
            if (q.status) params.push_back(std::string(to_string(*q.status)));
            const PgResult r = c.exec_params(sql, params);
            std::vector<JobRecord> out;
            for (int i = 0; i < r.rows(); ++i) out.push_back(read_job(r, i));
            return out;
        });
    }

    void update(const JobRecord& j) override {
        run([&](PgConnection& c) {
            c.exec_params(
                "UPDATE mist_jobs SET status = $1, started_at = $2, finished_at = $3,"
                " attempts = $4, spp_done = $5, spp_total = $6, stats = $7, error_code = $8,"
                " error_message = $9, units_done = $10 WHERE id = $11",
                {std::string(to_string(j.status)), j.started_at, j.finished_at, j.attempts,
                 j.spp_done, j.spp_total, j.stats.is_null() ? std::string() : j.stats.dump(),
                 j.error_code, j.error_message, j.units_done, j.id});
            return 0;
        });
    }

    bool remove(int64_t id) override {
        return run([&](PgConnection& c) {
            return with_transaction(c, [&](PgConnection& c) {
                // The job's row first: its lock waits for a put_files() that holds it, and the
                // statements after it see the files that one stored.
                const bool removed =
                    c.exec_params("DELETE FROM mist_jobs WHERE id = $1", {id}).affected_rows() > 0;
                for (const char* t : {"mist_units", "mist_job_workers", "mist_files"})
                    c.exec_params(std::string("DELETE FROM ") + t + " WHERE job_id = $1", {id});
                return removed;
            });
        });
    }

    std::vector<JobRecord> unfinished() override {
        return run([&](PgConnection& c) {
            const PgResult r = c.exec(std::string("SELECT ") + kColumns +
                                      " FROM mist_jobs WHERE status IN ('queued', 'running')"
                                      " ORDER BY id");
            std::vector<JobRecord> out;
            for (int i = 0; i < r.rows(); ++i) out.push_back(read_job(r, i));
            return out;
        });
    }

    std::vector<int64_t> job_ids(JobStatus status) override {
        return run([&](PgConnection& c) {
            const PgResult r =
                c.exec_params("SELECT id FROM mist_jobs WHERE status = $1 ORDER BY id",
                              {std::string(to_string(status))});
            std::vector<int64_t> out;
            for (int i = 0; i < r.rows(); ++i) out.push_back(r.int64(i, 0));
            return out;
        });
    }

    int64_t count_jobs(JobStatus status) override {
        return run([&](PgConnection& c) {
            return c
                .exec_params("SELECT COUNT(*) FROM mist_jobs WHERE status = $1",
                             {std::string(to_string(status))})
                .int64(0, 0);
        });
    }

    bool writable() override {
        try {
            run([&](PgConnection& c) {
                with_transaction(c, [](PgConnection& c) {
                    c.exec("DELETE FROM mist_probe");
                    c.exec("INSERT INTO mist_probe VALUES (1)");
                });
                return 0;
            });
            return true;
        } catch (const std::exception&) {
            return false;
        }
    }

    std::optional<ClaimedUnit> claim(const WorkerInfo& w, double lease_seconds,
                                     int max_attempts) override {
        return run([&](PgConnection& c) {
            return with_transaction(c, [&](PgConnection& c) -> std::optional<ClaimedUnit> {
                for (;;) {
                    const PgResult r = c.exec_params(
                        std::string(
                            "SELECT u.job_id, u.unit, u.attempt, u.state, u.spec FROM mist_units u"
                            " JOIN mist_jobs j ON j.id = u.job_id"
                            " WHERE j.status IN ('queued', 'running')"
                            " AND (j.build = '' OR j.build = $1) AND (j.kind = 'render' OR $2 = 1)"
                            " AND (u.state = 'queued' OR (u.state = 'leased' AND u.lease_expires "
                            "< ") +
                            kNow +
                            "))"
                            " AND NOT EXISTS (SELECT 1 FROM mist_job_workers f WHERE"
                            "   f.job_id = u.job_id AND f.worker = $3 AND f.failures >= $4)"
                            " ORDER BY j.priority DESC, j.id, u.unit LIMIT 1"
                            " FOR UPDATE OF u SKIP LOCKED",
                        {w.build, w.comparisons ? 1 : 0, w.name, kBlocklistFailures});
                    if (r.rows() == 0) return std::nullopt;
                    ClaimedUnit cu;
                    cu.lease.job_id = r.int64(0, 0);
                    cu.lease.unit = int(r.int64(0, 1));
                    const int attempt = int(r.int64(0, 2));
                    cu.took_expired = r.text(0, 3) == "leased";
                    cu.unit = nlohmann::json::parse(r.text(0, 4), nullptr, false);
                    if (cu.took_expired && attempt >= max_attempts) {
                        c.exec_params(
                            "UPDATE mist_units SET state = 'failed', error_code = 'unit_lost',"
                            " error_message = $1 WHERE job_id = $2 AND unit = $3",
                            {"unit " + std::to_string(cu.lease.unit) + ": its lease expired " +
                                 std::to_string(attempt) +
                                 " times (the worker rendering it stopped answering each time)",
                             cu.lease.job_id, cu.lease.unit});
                        continue;
                    }
                    cu.lease.attempt = attempt + 1;
                    cu.lease.worker = w.name;
                    c.exec_params(
                        std::string("UPDATE mist_units SET state = 'leased', attempt = $1,"
                                    " worker = $2, lease_expires = ") +
                            kNow + " + $3 WHERE job_id = $4 AND unit = $5",
                        {cu.lease.attempt, w.name, lease_seconds, cu.lease.job_id, cu.lease.unit});
                    cu.started_job =
                        c.exec_params(std::string("UPDATE mist_jobs SET status = 'running',"
                                                  " started_at = ") +
                                          kNow +
                                          ", attempts = attempts + 1, spp_done = 0"
                                          " WHERE id = $1 AND status = 'queued'",
                                      {cu.lease.job_id})
                            .affected_rows() > 0;
                    c.exec_params("UPDATE mist_jobs SET build = $1 WHERE id = $2 AND build = ''",
                                  {w.build, cu.lease.job_id});
                    const PgResult j = c.exec_params(
                        std::string("SELECT ") + kColumns + " FROM mist_jobs WHERE id = $1",
                        {cu.lease.job_id});
                    if (j.rows() == 0) throw std::runtime_error("claim: the job vanished");
                    cu.job = read_job(j, 0);
                    return cu;
                }
            });
        });
    }

    LeaseState heartbeat(const UnitLease& l, double lease_seconds) override {
        return run([&](PgConnection& c) {
            const PgResult r =
                c.exec_params(std::string("UPDATE mist_units u SET lease_expires = ") + kNow +
                                  " + $1 FROM mist_jobs j WHERE j.id = u.job_id AND u.job_id = $2"
                                  " AND u.unit = $3 AND u.attempt = $4 AND u.state = 'leased'"
                                  " AND j.status IN ('queued', 'running') RETURNING 1",
                              {lease_seconds, l.job_id, l.unit, l.attempt});
            if (r.rows() > 0) return LeaseState::Held;
            const PgResult s = c.exec_params(
                "SELECT u.state, u.attempt, j.status FROM mist_units u JOIN mist_jobs j"
                " ON j.id = u.job_id WHERE u.job_id = $1 AND u.unit = $2",
                {l.job_id, l.unit});
            if (s.rows() == 0) return LeaseState::Canceled;  // the job finished or was deleted
            const std::optional<JobStatus> status = job_status_from_string(s.text(0, 2));
            if (!status || is_finished(*status)) return LeaseState::Canceled;
            return LeaseState::Lost;
        });
    }

    bool commit(const UnitLease& l, const UnitOutput& out) override {
        return run([&](PgConnection& c) {
            return with_transaction(c, [&](PgConnection& c) {
                const PgResult r = c.exec_params(
                    "UPDATE mist_units SET state = 'done', film = $1, stats = $2, seconds = $3,"
                    " samples = $7, lease_expires = 0 WHERE job_id = $4 AND unit = $5"
                    " AND attempt = $6 AND state = 'leased'",
                    {PgParam::bytes(out.film), out.stats.dump(), out.seconds, l.job_id, l.unit,
                     l.attempt, out.samples});
                if (r.affected_rows() == 0) return false;
                count_job_worker(c, l, 1, 0);
                return true;
            });
        });
    }

    void fail_unit(const UnitLease& l, const std::string& code, const std::string& message,
                   bool permanent, int max_attempts) override {
        run([&](PgConnection& c) {
            with_transaction(c, [&](PgConnection& c) {
                const bool final = permanent || l.attempt >= max_attempts;
                const PgResult r = c.exec_params(
                    "UPDATE mist_units SET state = $1, worker = '', lease_expires = 0,"
                    " error_code = $2, error_message = $3 WHERE job_id = $4 AND unit = $5"
                    " AND attempt = $6 AND state = 'leased'",
                    {final ? "failed" : "queued", code, message, l.job_id, l.unit, l.attempt});
                if (r.affected_rows() > 0) count_job_worker(c, l, 0, 1);
            });
            return 0;
        });
    }

    void release_unit(const UnitLease& l) override {
        run([&](PgConnection& c) {
            c.exec_params(
                "UPDATE mist_units SET state = 'queued', attempt = attempt - 1, worker = '',"
                " lease_expires = 0 WHERE job_id = $1 AND unit = $2 AND attempt = $3"
                " AND state = 'leased'",
                {l.job_id, l.unit, l.attempt});
            return 0;
        });
    }

    UnitCounts unit_counts(int64_t job_id) override {
        return run([&](PgConnection& c) {
            return read_counts(
                c.exec_params("SELECT state, COUNT(*), SUM(seconds), SUM(samples) FROM mist_units"
                              " WHERE job_id = $1"
                              " GROUP BY state",
                              {job_id}));
        });
    }

    UnitCounts unit_totals() override {
        return run([&](PgConnection& c) {
            return read_counts(
                c.exec("SELECT u.state, COUNT(*), SUM(u.seconds), SUM(u.samples) FROM mist_units u"
                       " JOIN mist_jobs j"
                       " ON j.id = u.job_id WHERE j.status IN ('queued', 'running')"
                       " GROUP BY u.state"));
        });
    }

    std::optional<UnitOutput> unit_output(int64_t job_id, int unit) override {
        return run([&](PgConnection& c) -> std::optional<UnitOutput> {
            const PgResult r = c.exec_params(
                "SELECT film, stats, seconds, samples FROM mist_units WHERE job_id = $1"
                " AND unit = $2 AND state = 'done'",
                {job_id, unit});
            if (r.rows() == 0) return std::nullopt;
            UnitOutput out;
            out.unit = unit;
            out.film = r.is_null(0, 0) ? std::string() : r.bytes(0, 0);
            out.stats = nlohmann::json::parse(r.text(0, 1), nullptr, false);
            out.seconds = r.float64(0, 2);
            out.samples = r.int64(0, 3);
            return out;
        });
    }

    std::optional<UnitFailure> unit_failure(int64_t job_id) override {
        return run([&](PgConnection& c) -> std::optional<UnitFailure> {
            const PgResult r = c.exec_params(
                "SELECT unit, error_code, error_message FROM mist_units WHERE job_id = $1"
                " AND state = 'failed' ORDER BY unit LIMIT 1",
                {job_id});
            if (r.rows() == 0) return std::nullopt;
            return UnitFailure{int(r.int64(0, 0)), r.text(0, 1), r.text(0, 2)};
        });
    }

    void remove_units(int64_t job_id) override {
        run([&](PgConnection& c) {
            c.exec_params("DELETE FROM mist_units WHERE job_id = $1", {job_id});
            return 0;
        });
    }

    void put_files(int64_t job_id, const std::vector<JobFile>& files) override {
        run([&](PgConnection& c) {
            with_transaction(c, [&](PgConnection& c) {
                // The job's row held against deletes (not updates) until the files are in: a
                // remove() at the same time deletes them with the job, or has deleted the job
                // and none are stored.
                if (c.exec_params("SELECT 1 FROM mist_jobs WHERE id = $1 FOR KEY SHARE", {job_id})
                        .rows() == 0)
                    return;
                for (const JobFile& f : files)
                    c.exec_params(
                        "INSERT INTO mist_files (job_id, name, data) VALUES ($1, $2, $3)"
                        " ON CONFLICT (job_id, name) DO UPDATE SET data = excluded.data",
                        {job_id, f.name, PgParam::bytes(f.data)});
            });
            return 0;
        });
    }

    std::optional<std::string> get_file(int64_t job_id, const std::string& name) override {
        return run([&](PgConnection& c) -> std::optional<std::string> {
            const PgResult r = c.exec_params(
                "SELECT data FROM mist_files WHERE job_id = $1 AND name = $2", {job_id, name});
            if (r.rows() == 0) return std::nullopt;
            return r.bytes(0, 0);
        });
    }

    void worker_seen(const WorkerInfo& w, const std::string& current,
                     const WorkerCounts& add) override {
        run([&](PgConnection& c) {
            c.exec_params(
                std::string("INSERT INTO mist_workers (name, host, threads, version, build,"
                            " current, started_at, last_seen, units_done, failures,"
                            " lease_expirations, commits_refused, leases_lost)"
                            " VALUES ($1, $2, $3, $4, $5, $6, ") +
                    kNow + ", " + kNow +
                    ", $7, $8, $9, $10, $11) ON CONFLICT (name) DO UPDATE SET"
                    " host = excluded.host, threads = excluded.threads,"
                    " version = excluded.version, build = excluded.build,"
                    " current = excluded.current, last_seen = excluded.last_seen,"
                    " units_done = mist_workers.units_done + excluded.units_done,"
                    " failures = mist_workers.failures + excluded.failures,"
                    " lease_expirations = mist_workers.lease_expirations"
                    "   + excluded.lease_expirations,"
                    " commits_refused = mist_workers.commits_refused + excluded.commits_refused,"
                    " leases_lost = mist_workers.leases_lost + excluded.leases_lost",
                {w.name, w.host, w.threads, w.version, w.build, current, add.units_done,
                 add.failures, add.lease_expirations, add.commits_refused, add.leases_lost});
            return 0;
        });
    }

    std::vector<WorkerRecord> workers() override {
        return run([&](PgConnection& c) {
            const PgResult r = c.exec(
                "SELECT name, host, threads, version, build, current, started_at,"
                " last_seen, units_done, failures, lease_expirations, commits_refused,"
                " leases_lost FROM mist_workers ORDER BY name");
            std::vector<WorkerRecord> out;
            for (int i = 0; i < r.rows(); ++i) {
                WorkerRecord w;
                w.info.name = r.text(i, 0);
                w.info.host = r.text(i, 1);
                w.info.threads = int(r.int64(i, 2));
                w.info.version = r.text(i, 3);
                w.info.build = r.text(i, 4);
                w.current = r.text(i, 5);
                w.started_at = r.float64(i, 6);
                w.last_seen = r.float64(i, 7);
                w.counts.units_done = r.int64(i, 8);
                w.counts.failures = r.int64(i, 9);
                w.counts.lease_expirations = r.int64(i, 10);
                w.counts.commits_refused = r.int64(i, 11);
                w.counts.leases_lost = r.int64(i, 12);
                out.push_back(std::move(w));
            }
            return out;
        });
    }

    std::vector<std::string> job_workers(int64_t job_id) override {
        return run([&](PgConnection& c) {
            const PgResult r = c.exec_params(
                "SELECT worker FROM mist_job_workers WHERE job_id = $1 AND units_done > 0"
                " ORDER BY worker",
                {job_id});
            std::vector<std::string> out;
            for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
            return out;
        });
    }

  private:
    /// Creates the tables unless this schema version is there already. The check comes first
    /// and takes no lock: DDL on tables that workers are claiming from (CREATE INDEX IF NOT
    /// EXISTS locks the table even when the index exists) deadlocks with their claims.
    void create_schema() {
        const auto current = [&](PgConnection& c) {
            if (c.exec("SELECT to_regclass('mist_schema') IS NOT NULL").text(0, 0) != "t")
                return false;
            const PgResult r = c.exec("SELECT MAX(version) FROM mist_schema");
            return !r.is_null(0, 0) && r.int64(0, 0) >= kSchemaVersion;
        };
        if (current(m_conn)) return;
        with_transaction(m_conn, [&](PgConnection& c) {
            c.exec_params("SELECT pg_advisory_xact_lock($1)", {kSchemaLockKey});
            if (current(c)) return;
            c.exec(
                "CREATE TABLE IF NOT EXISTS mist_jobs ("
                " id BIGSERIAL PRIMARY KEY, kind TEXT NOT NULL DEFAULT 'render',"
                " name TEXT NOT NULL DEFAULT '', status TEXT NOT NULL,"
                " priority INTEGER NOT NULL DEFAULT 0, spec TEXT NOT NULL,"
                " idempotency_key BYTEA UNIQUE, body_hash TEXT NOT NULL DEFAULT '',"
                " created_at DOUBLE PRECISION NOT NULL,"
                " started_at DOUBLE PRECISION NOT NULL DEFAULT 0,"
                " finished_at DOUBLE PRECISION NOT NULL DEFAULT 0,"
                " attempts INTEGER NOT NULL DEFAULT 0, spp_done BIGINT NOT NULL DEFAULT 0,"
                " spp_total BIGINT NOT NULL DEFAULT 0, stats TEXT NOT NULL DEFAULT '',"
                " error_code TEXT NOT NULL DEFAULT '', error_message TEXT NOT NULL DEFAULT '',"
                " units_done BIGINT NOT NULL DEFAULT 0, units_total BIGINT NOT NULL DEFAULT 0,"
                " build TEXT NOT NULL DEFAULT '', pixels BIGINT NOT NULL DEFAULT 0);"
                "CREATE INDEX IF NOT EXISTS mist_jobs_status ON mist_jobs(status);"
                "CREATE TABLE IF NOT EXISTS mist_units ("
                " job_id BIGINT NOT NULL, unit INTEGER NOT NULL, spec TEXT NOT NULL,"
                " state TEXT NOT NULL DEFAULT 'queued', attempt INTEGER NOT NULL DEFAULT 0,"
                " worker TEXT NOT NULL DEFAULT '',"
                " lease_expires DOUBLE PRECISION NOT NULL DEFAULT 0, film BYTEA,"
                " stats TEXT NOT NULL DEFAULT '', seconds DOUBLE PRECISION NOT NULL DEFAULT 0,"
                " samples BIGINT NOT NULL DEFAULT 0,"
                " error_code TEXT NOT NULL DEFAULT '', error_message TEXT NOT NULL DEFAULT '',"
                " PRIMARY KEY (job_id, unit));"
                "CREATE INDEX IF NOT EXISTS mist_units_open ON mist_units(job_id, unit)"
                " WHERE state IN ('queued', 'leased');"
                "CREATE TABLE IF NOT EXISTS mist_workers ("
                " name TEXT PRIMARY KEY, host TEXT NOT NULL, threads INTEGER NOT NULL,"
                " version TEXT NOT NULL, build TEXT NOT NULL, current TEXT NOT NULL,"
                " started_at DOUBLE PRECISION NOT NULL, last_seen DOUBLE PRECISION NOT NULL,"
                " units_done BIGINT NOT NULL DEFAULT 0, failures BIGINT NOT NULL DEFAULT 0,"
                " lease_expirations BIGINT NOT NULL DEFAULT 0,"
                " commits_refused BIGINT NOT NULL DEFAULT 0,"
                " leases_lost BIGINT NOT NULL DEFAULT 0);"
                "CREATE TABLE IF NOT EXISTS mist_job_workers ("
                " job_id BIGINT NOT NULL, worker TEXT NOT NULL,"
                " units_done BIGINT NOT NULL DEFAULT 0, failures BIGINT NOT NULL DEFAULT 0,"
                " PRIMARY KEY (job_id, worker));"
                "CREATE TABLE IF NOT EXISTS mist_files ("
                " job_id BIGINT NOT NULL, name TEXT NOT NULL, data BYTEA NOT NULL,"
                " PRIMARY KEY (job_id, name));"
                "CREATE TABLE IF NOT EXISTS mist_probe (x INTEGER);"
                "CREATE TABLE IF NOT EXISTS mist_schema (version INTEGER NOT NULL)");
            c.exec_params("INSERT INTO mist_schema VALUES ($1)", {kSchemaVersion});
        });
    }

    void count_job_worker(PgConnection& c, const UnitLease& l, int64_t done, int64_t failed) {
        c.exec_params(
            "INSERT INTO mist_job_workers (job_id, worker, units_done, failures)"
            " VALUES ($1, $2, $3, $4) ON CONFLICT (job_id, worker) DO UPDATE SET"
            " units_done = mist_job_workers.units_done + excluded.units_done,"
            " failures = mist_job_workers.failures + excluded.failures",
            {l.job_id, l.worker, done, failed});
    }

    /// Runs `fn` on the connection, under the store's lock. A lost connection is opened again
    /// once, at once; when that fails too, or the server refuses writes, the caller gets
    /// StoreUnavailable (HTTP 503, or 507 when the server is out of disk) and may retry: the
    /// workers and the coordinator back off, a client is told Retry-After.
    template <typename Fn>
    auto run(Fn&& fn) -> decltype(fn(std::declval<PgConnection&>())) {
        std::lock_guard lock(m_mutex);
        for (int attempt = 0;; ++attempt) {
            try {
                if (!m_conn.ok()) m_conn = connect_farm_session(m_uri, kConnectTimeoutSeconds);
                return fn(m_conn);
            } catch (const PgError& e) {
                // Whatever failed, the connection is not left inside a failed transaction
                // (every later statement would be refused with 25P02).
                if (!e.connection_lost && m_conn.in_transaction()) pg_rollback_quietly(m_conn);
                // Class 40 (a deadlock, a serialization failure): the transaction was rolled
                // back whole, and running it again is what the server asks for.
                if (e.sqlstate.rfind("40", 0) == 0 && attempt < 3) continue;
                if (e.connection_lost && attempt == 0) {
                    spdlog::warn("job store {}: connection lost ({}); reconnecting",
                                 m_conn.redacted_uri(), e.what());
                    m_conn = PgConnection();
                    continue;
                }
                // 53100 disk_full; 25006 read_only_sql_transaction; class 53 insufficient
                // resources; a connection that cannot be made.
                if (e.sqlstate == "53100") throw StoreUnavailable(e.what(), true);
                if (e.connection_lost || e.sqlstate == "25006" || e.sqlstate.rfind("53", 0) == 0)
                    throw StoreUnavailable(e.what(), false);
                throw;
            }
        }
    }

    std::string m_uri;
    std::mutex m_mutex;
    PgConnection m_conn;
};

}  // namespace

std::unique_ptr<JobStore> open_pg_job_store(const std::string& uri) {
    return std::make_unique<PgJobStore>(uri);
}

}  // namespace mist::server
