#pragma once
// A small RAII layer over libpq's C API for the farm's PostgreSQL job store: one connection, its
// results, typed parameters, errors that say whether the connection is gone, transactions,
// reconnecting with backoff, and store URIs with the password redacted for log lines.
//
// Results are read in text format, bytea included (PQunescapeBytea decodes the server's `\x...`
// hex): libpq's result format is one choice for every column of a query, and binary results
// would need a decoder per column type (big-endian integers, float bit patterns, timestamps in
// microseconds since 2000). Only bytea parameters are sent in binary format, so bytes travel
// unescaped to the server; on the way back hex doubles them on the wire, which the store's
// sizes (checkpoints of a few MB) can afford.
//
// Credentials: a store URI may carry a password (URI userinfo, `password=` query parameter or
// keyword/value `password=`); libpq's environment (PGPASSWORD) and password file (PGPASSFILE,
// ~/.pgpass) work as libpq documents them. No message of a PgError built here contains the
// password: each is scrubbed of the URI's password and of PGPASSWORD's value.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

struct pg_conn;    // libpq's PGconn
struct pg_result;  // libpq's PGresult

namespace mist::server {

/// A failed connection attempt, statement or result read.
struct PgError : std::runtime_error {
    PgError(const std::string& what, std::string sqlstate, bool connection_lost)
        : std::runtime_error(what),
          sqlstate(std::move(sqlstate)),
          connection_lost(connection_lost) {}
    /// The server's SQLSTATE (5 characters, e.g. 42P01); empty for connection failures and for
    /// errors found on this side (a NULL read as a number, say).
    std::string sqlstate;
    /// The connection is unusable (it broke, or the server is shutting down or crashed:
    /// SQLSTATE class 08, 57P01..57P03): reconnect, e.g. with connect_with_backoff, and retry.
    bool connection_lost;
};

/// An integer type whose every value fits int64 (bool is not one).
template <typename T>
concept PgInteger = std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                    (std::is_signed_v<T> || sizeof(T) < sizeof(int64_t));

/// One parameter of PgConnection::exec_params: NULL, text (its type is inferred by the server,
/// so it can stand for any type written as text), an integer (int8), a double (float8) or bytes
/// (bytea, sent in binary format: any byte, zero included).
class PgParam {
  public:
    enum class Kind { Null, Text, Int64, Float64, Bytes };

    PgParam(std::nullptr_t) {}
    PgParam(std::string text) : m_kind(Kind::Text), m_value(std::move(text)) {}
    PgParam(std::string_view text) : m_kind(Kind::Text), m_value(text) {}
    PgParam(const char* text) : m_kind(Kind::Text), m_value(text) {}
    /// Any integer that fits int64 (a uint64_t does not: cast it where it is known to fit).
    template <PgInteger T>
    PgParam(T value) : PgParam(Kind::Int64, format_int64(int64_t(value))) {}
    /// NaN and the infinities as PostgreSQL spells them; finite values round-trip exactly.
    PgParam(double value) : PgParam(Kind::Float64, format_float64(value)) {}
    PgParam(bool) = delete;  ///< ambiguous: write "true" / "false" as text
    static PgParam bytes(std::string data) { return PgParam(Kind::Bytes, std::move(data)); }
    static PgParam bytes(const void* data, size_t size) {
        return bytes(std::string(static_cast<const char*>(data), size));
    }

    Kind kind() const { return m_kind; }
    /// The text sent (Text, Int64, Float64) or the raw bytes (Bytes); empty for Null.
    const std::string& value() const { return m_value; }

  private:
    PgParam(Kind kind, std::string value) : m_kind(kind), m_value(std::move(value)) {}
    static std::string format_int64(int64_t v);
    static std::string format_float64(double v);
    Kind m_kind = Kind::Null;
    std::string m_value;
};

/// The result of one statement; owns its PGresult. Rows and columns count from 0; an index out
/// of range throws std::out_of_range. The typed readers throw PgError (no SQLSTATE) on NULL (check
/// is_null first) and on text that is not of the type asked for.
class PgResult {
  public:
    /// Takes ownership of `result` (nullptr: an empty result).
    explicit PgResult(pg_result* result) : m_result(result) {}
    ~PgResult();
    PgResult(PgResult&& other) noexcept : m_result(std::exchange(other.m_result, nullptr)) {}
    PgResult& operator=(PgResult&& other) noexcept;
    PgResult(const PgResult&) = delete;
    PgResult& operator=(const PgResult&) = delete;

    int rows() const;
    int columns() const;
    /// The index of the column named `name`; throws std::out_of_range when there is none.
    int column(const std::string& name) const;
    bool is_null(int row, int col) const;
    std::string text(int row, int col) const;
    int64_t int64(int row, int col) const;
    /// Also reads PostgreSQL's NaN, Infinity and -Infinity.
    double float64(int row, int col) const;
    /// A bytea value, decoded (hex or the older escape format).
    std::string bytes(int row, int col) const;
    /// Rows inserted, updated, deleted, selected... by the statement (PQcmdTuples); 0 when it
    /// reports none (BEGIN, CREATE TABLE).
    int64_t affected_rows() const;
    /// The command tag, e.g. "INSERT 0 1", "COMMIT" or "ROLLBACK".
    std::string command_status() const;
    /// The PGresult itself, still owned by this object (nullptr when empty).
    const pg_result* raw() const { return m_result; }

  private:
    const char* value_or_throw(int row, int col, const char* type) const;
    pg_result* m_result = nullptr;
};

/// One libpq connection. Not thread-safe: one thread at a time, as libpq asks. A default-made or
/// moved-from connection is not connected: ok() is false and exec throws (connection_lost).
class PgConnection {
  public:
    /// Connects to `uri` (postgresql://, postgres:// or keyword/value form, as libpq takes it),
    /// giving up after `timeout_seconds` (fractions count; 0 or less: no limit). The wait is
    /// this side's, over libpq's asynchronous connect, since libpq's own connect_timeout counts
    /// whole seconds, at least 2; the URI's connect_timeout is replaced by this one. Sets
    /// application_name=mist, and TCP limits that end the connection about 10 s after the
    /// network to the server dies (tcp_user_timeout=10000, keepalives=1, keepalives_idle=5,
    /// keepalives_interval=2, keepalives_count=3), unless the URI sets them: a statement on such
    /// a connection fails with connection_lost instead of blocking for minutes. Throws PgError
    /// (connection_lost, no SQLSTATE) with libpq's reason and the redacted URI.
    static PgConnection connect(const std::string& uri, double timeout_seconds);

    PgConnection() = default;
    ~PgConnection();
    PgConnection(PgConnection&& other) noexcept;
    PgConnection& operator=(PgConnection&& other) noexcept;
    PgConnection(const PgConnection&) = delete;
    PgConnection& operator=(const PgConnection&) = delete;

    /// Runs `sql` (one or more statements, no parameters); returns the last one's result.
    /// Throws PgError on failure; COPY is not supported.
    PgResult exec(const std::string& sql);
    /// Runs one statement with parameters $1, $2, ... Throws PgError on failure.
    PgResult exec_params(const std::string& sql, const std::vector<PgParam>& params);

    /// PQstatus is CONNECTION_OK: the last exchange with the server worked. A connection the
    /// server dropped while idle still reads true until the next statement fails.
    bool ok() const;
    /// Inside a transaction block, a failed one included (PQtransactionStatus).
    bool in_transaction() const;
    /// Reconnects with the same parameters and timeout. Throws PgError (connection_lost) when
    /// that fails; the connection stays unusable then.
    void reset();
    /// The URI, password replaced by ***: for log lines.
    const std::string& redacted_uri() const { return m_redacted_uri; }

  private:
    PgConnection(pg_conn* conn, std::string redacted_uri, std::vector<std::string> secrets,
                 double timeout_seconds);
    PgResult results(bool sent);
    PgError error(const std::string& what, std::string sqlstate) const;
    void wait_connected(bool resetting);
    void end_copy(int status);

    pg_conn* m_conn = nullptr;
    std::string m_redacted_uri;
    std::vector<std::string> m_secrets;  ///< scrubbed from every message: the password's spellings
    double m_timeout_seconds = 0;
};

/// A connection of the farm's store or coordinator: connect(), then the session settings that
/// let the server, too, find a dead peer in seconds. Without them the server keeps a cut
/// worker's session (and its row locks, which SKIP LOCKED claims pass by) or a cut
/// coordinator's advisory lock for the kernel's default keepalive time, two hours.
PgConnection connect_farm_session(const std::string& uri, double timeout_seconds);

/// `uri` with its password replaced by *** wherever it is given: URI userinfo
/// (postgresql://user:***@host/db), a `password=` query parameter, a keyword/value `password=`
/// (quoted or not). Anything else is kept as written; a URI without password comes back as is.
std::string redact_store_uri(const std::string& uri);

/// Commits; throws PgError when COMMIT fails or reports ROLLBACK (an error inside the transaction
/// that the caller caught left it aborted: SQLSTATE 25P02).
void pg_commit(PgConnection& conn);
/// ROLLBACK after an error; itself never throws (a lost connection rolls back on the server).
void pg_rollback_quietly(PgConnection& conn) noexcept;

/// BEGIN, `fn(conn)`, COMMIT; ROLLBACK when fn throws, then rethrows. Returns what fn returns.
/// A COMMIT that fails with a server error committed nothing; one that fails with
/// connection_lost may have committed before the connection broke, so a retry must be safe to
/// repeat (or check first).
template <typename Fn>
std::invoke_result_t<Fn&, PgConnection&> with_transaction(PgConnection& conn, Fn&& fn) {
    using R = std::invoke_result_t<Fn&, PgConnection&>;
    conn.exec("BEGIN");
    // COMMIT stays outside the try: a failed COMMIT has already ended the transaction.
    auto guarded = [&]() -> R {
        try {
            return fn(conn);
        } catch (...) {
            pg_rollback_quietly(conn);
            throw;
        }
    };
    if constexpr (std::is_void_v<R>) {
        guarded();
        pg_commit(conn);
    } else {
        R result = guarded();
        pg_commit(conn);
        return result;
    }
}

/// Delays between connection attempts of connect_with_backoff.
struct PgBackoff {
    double connect_timeout_s = 5;  ///< each attempt's own limit
    double first_delay_s = 0.05;
    double max_delay_s = 2;  ///< the delay doubles after each failure up to this
};

/// Connects to `uri`, retrying after each failure while `keep_trying()` holds (asked after each
/// failure and during the waits, every 50 ms at most). The n-th wait is first_delay_s * 2^(n-1),
/// at most max_delay_s, jittered down to as little as half, so that workers that lost the server
/// together do not come back together. Logs failures (spdlog warn, with the redacted URI: the
/// first, then the 2nd, 4th, 8th...) and the success that follows them. Throws the last PgError
/// when keep_trying() says stop.
PgConnection connect_with_backoff(const std::string& uri, const std::function<bool()>& keep_trying,
                                  const PgBackoff& backoff = {});

}  // namespace mist::server
