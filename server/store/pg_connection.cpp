#include "server/store/pg_connection.h"

#include <libpq-fe.h>
#include <poll.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <system_error>
#include <thread>

namespace mist::server {
namespace {

// Type OIDs of the parameters (PostgreSQL's catalog/pg_type.h, which libpq-dev does not ship).
constexpr Oid kInt8Oid = 20;
constexpr Oid kFloat8Oid = 701;
constexpr Oid kByteaOid = 17;

using Clock = std::chrono::steady_clock;

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
    return s.size() >= prefix.size() &&
           std::equal(prefix.begin(), prefix.end(), s.begin(), [](char a, char b) {
               return std::tolower(static_cast<unsigned char>(a)) ==
                      std::tolower(static_cast<unsigned char>(b));
           });
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::string percent_decode(std::string_view s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 &&
            hex_digit(s[i + 2]) >= 0) {
            out += char(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

/// Where a password is written in a store URI: [begin, end) of the original text, and the
/// password itself (decoded or unquoted) for scrubbing messages.
struct PasswordSpan {
    size_t begin, end;
    std::string value;
};

size_t uri_scheme_length(std::string_view uri) {
    for (std::string_view scheme : {"postgresql://", "postgres://"})
        if (starts_with_nocase(uri, scheme)) return scheme.size();
    return 0;
}

// postgresql://[user[:password]@][host][:port][,...][/dbname][?param=value&...]
std::vector<PasswordSpan> uri_password_spans(std::string_view uri, size_t scheme_length) {
    std::vector<PasswordSpan> spans;
    const std::string_view rest = uri.substr(scheme_length);
    // The userinfo ends at the last '@', so that a password with an unencoded '@' or '/' is still
    // redacted whole; an '@' inside a query value ("?application_name=a@b") does not count.
    size_t at = rest.rfind('@');
    const size_t query = rest.find('?');
    if (at != std::string_view::npos && query < at &&
        rest.substr(query, at - query).find('=') != std::string_view::npos)
        at = query == 0 ? std::string_view::npos : rest.rfind('@', query - 1);
    if (at != std::string_view::npos) {
        const size_t colon = rest.substr(0, at).find(':');
        if (colon != std::string_view::npos && colon + 1 < at) {
            const size_t b = scheme_length + colon + 1, e = scheme_length + at;
            spans.push_back({b, e, percent_decode(uri.substr(b, e - b))});
        }
    }
    const size_t q =
        uri.find('?', at == std::string_view::npos ? scheme_length : scheme_length + at + 1);
    if (q == std::string_view::npos) return spans;
    size_t p = q + 1;
    while (p <= uri.size()) {
        size_t amp = uri.find('&', p);
        if (amp == std::string_view::npos) amp = uri.size();
        const std::string_view param = uri.substr(p, amp - p);
        const size_t eq = param.find('=');
        if (eq != std::string_view::npos && percent_decode(param.substr(0, eq)) == "password" &&
            eq + 1 < param.size()) {
            const size_t b = p + eq + 1;
            spans.push_back({b, amp, percent_decode(uri.substr(b, amp - b))});
        }
        p = amp + 1;
    }
    return spans;
}

// host=db1 port=5432 password='it''s' ...: libpq's keyword/value form (values quoted with '...'
// or bare, backslash escaping the next character).
std::vector<PasswordSpan> keyword_password_spans(std::string_view s) {
    std::vector<PasswordSpan> spans;
    auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && space(s[i])) ++i;
        const size_t key_begin = i;
        while (i < s.size() && s[i] != '=' && !space(s[i])) ++i;
        const std::string_view key = s.substr(key_begin, i - key_begin);
        while (i < s.size() && space(s[i])) ++i;
        if (i >= s.size() || s[i] != '=') break;  // malformed: libpq refuses it too
        ++i;
        while (i < s.size() && space(s[i])) ++i;
        const size_t value_begin = i;
        std::string value;
        if (i < s.size() && s[i] == '\'') {
            for (++i; i < s.size() && s[i] != '\''; ++i) {
                if (s[i] == '\\' && i + 1 < s.size()) ++i;
                value += s[i];
            }
            if (i < s.size()) ++i;  // the closing quote
        } else {
            for (; i < s.size() && !space(s[i]); ++i) {
                if (s[i] == '\\' && i + 1 < s.size()) ++i;
                value += s[i];
            }
        }
        if (key == "password" && i > value_begin) spans.push_back({value_begin, i, value});
    }
    return spans;
}

std::vector<PasswordSpan> password_spans(std::string_view uri) {
    if (const size_t n = uri_scheme_length(uri)) return uri_password_spans(uri, n);
    if (uri.find('=') != std::string_view::npos) return keyword_password_spans(uri);
    return {};
}

/// Every spelling of the password that a message could repeat: as written in the URI, decoded,
/// as libpq parses it, and PGPASSWORD's value. Longest first, so that a secret containing
/// another is replaced whole.
std::vector<std::string> uri_secrets(const std::string& uri) {
    std::vector<std::string> secrets;
    for (const PasswordSpan& s : password_spans(uri)) {
        secrets.push_back(uri.substr(s.begin, s.end - s.begin));
        secrets.push_back(s.value);
    }
    char* err = nullptr;
    if (PQconninfoOption* opts = PQconninfoParse(uri.c_str(), &err)) {
        for (PQconninfoOption* o = opts; o->keyword; ++o)
            if (std::strcmp(o->keyword, "password") == 0 && o->val) secrets.push_back(o->val);
        PQconninfoFree(opts);
    }
    PQfreemem(err);
    if (const char* env = std::getenv("PGPASSWORD")) secrets.push_back(env);
    std::erase_if(secrets, [](const std::string& s) { return s.empty(); });
    std::sort(secrets.begin(), secrets.end(), [](const std::string& a, const std::string& b) {
        return a.size() != b.size() ? a.size() > b.size() : a < b;
    });
    secrets.erase(std::unique(secrets.begin(), secrets.end()), secrets.end());
    return secrets;
}

std::string scrub(std::string text, const std::vector<std::string>& secrets) {
    for (const std::string& s : secrets) {
        for (size_t p = text.find(s); p != std::string::npos; p = text.find(s, p + 3))
            text.replace(p, s.size(), "***");
    }
    return text;
}

/// libpq's multi-line messages ("...\n\tThis probably means...") as one log-friendly line.
std::string one_line(const char* message) {
    std::string out;
    bool gap = false;
    for (const char* p = message ? message : ""; *p; ++p) {
        if (std::isspace(static_cast<unsigned char>(*p))) {
            gap = !out.empty();
        } else {
            if (gap) out += ' ';
            gap = false;
            out += *p;
        }
    }
    return out;
}

bool lost_sqlstate(const std::string& sqlstate) {
    return sqlstate.starts_with("08") || sqlstate == "57P01" || sqlstate == "57P02" ||
           sqlstate == "57P03";
}

std::string format_seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", s);
    return buf;
}

// Notices (e.g. "relation already exists, skipping") go to the log, not to stderr.
void log_notice(void*, const PGresult* result) {
    const std::string text = one_line(PQresultErrorMessage(result));
    const char* severity = PQresultErrorField(result, PG_DIAG_SEVERITY_NONLOCALIZED);
    if (severity && std::strcmp(severity, "WARNING") == 0)
        spdlog::warn("postgresql: {}", text);
    else
        spdlog::debug("postgresql: {}", text);
}

}  // namespace

// ---------------------------------------------------------------- PgParam

std::string PgParam::format_int64(int64_t v) {
    char buf[24];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string PgParam::format_float64(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
    char buf[32];  // the shortest text that reads back as the same double
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// ---------------------------------------------------------------- PgResult

PgResult::~PgResult() {
    PQclear(m_result);
}

PgResult& PgResult::operator=(PgResult&& other) noexcept {
    if (this != &other) {
        PQclear(m_result);
        m_result = std::exchange(other.m_result, nullptr);
    }
    return *this;
}

int PgResult::rows() const {
    return PQntuples(m_result);
}

int PgResult::columns() const {
    return PQnfields(m_result);
}

int PgResult::column(const std::string& name) const {
    const int c = PQfnumber(m_result, name.c_str());
    if (c < 0) throw std::out_of_range("no column \"" + name + "\" in the result");
    return c;
}

bool PgResult::is_null(int row, int col) const {
    if (row < 0 || row >= rows() || col < 0 || col >= columns())
        throw std::out_of_range("row " + std::to_string(row) + ", column " + std::to_string(col) +
                                " is outside the result (" + std::to_string(rows()) + " x " +
                                std::to_string(columns()) + ")");
    return PQgetisnull(m_result, row, col) != 0;
}

const char* PgResult::value_or_throw(int row, int col, const char* type) const {
    if (is_null(row, col))
        throw PgError(std::string("column ") + PQfname(m_result, col) + " of row " +
                          std::to_string(row) + " is NULL, read as " + type,
                      "", false);
    return PQgetvalue(m_result, row, col);
}

std::string PgResult::text(int row, int col) const {
    const char* v = value_or_throw(row, col, "text");
    return std::string(v, size_t(PQgetlength(m_result, row, col)));
}

int64_t PgResult::int64(int row, int col) const {
    const char* v = value_or_throw(row, col, "an integer");
    const char* end = v + PQgetlength(m_result, row, col);
    int64_t out = 0;
    const auto [p, ec] = std::from_chars(v, end, out);
    if (ec != std::errc() || p != end)
        throw PgError(std::string("column ") + PQfname(m_result, col) + " of row " +
                          std::to_string(row) + " is not a 64-bit integer: \"" +
                          std::string(v, end) + "\"",
                      "", false);
    return out;
}

double PgResult::float64(int row, int col) const {
    const char* v = value_or_throw(row, col, "a number");
    const std::string_view s(v, size_t(PQgetlength(m_result, row, col)));
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
    double out = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    if (ec != std::errc() || p != s.data() + s.size())
        throw PgError(std::string("column ") + PQfname(m_result, col) + " of row " +
                          std::to_string(row) + " is not a number: \"" + std::string(s) + "\"",
                      "", false);
    return out;
}

std::string PgResult::bytes(int row, int col) const {
    const char* v = value_or_throw(row, col, "bytes");
    size_t n = 0;
    unsigned char* decoded = PQunescapeBytea(reinterpret_cast<const unsigned char*>(v), &n);
    if (!decoded)
        throw PgError(std::string("column ") + PQfname(m_result, col) + " of row " +
                          std::to_string(row) + " is not bytea text (or out of memory)",
                      "", false);
    std::string out(reinterpret_cast<const char*>(decoded), n);
    PQfreemem(decoded);
    return out;
}

int64_t PgResult::affected_rows() const {
    const char* t = PQcmdTuples(m_result);
    int64_t n = 0;
    if (t && *t) std::from_chars(t, t + std::strlen(t), n);
    return n;
}

std::string PgResult::command_status() const {
    const char* s = PQcmdStatus(m_result);
    return s ? s : "";
}

// ---------------------------------------------------------------- PgConnection

PgConnection::PgConnection(pg_conn* conn, std::string redacted_uri,
                           std::vector<std::string> secrets, double timeout_seconds)
    : m_conn(conn),
      m_redacted_uri(std::move(redacted_uri)),
      m_secrets(std::move(secrets)),
      m_timeout_seconds(timeout_seconds) {}

PgConnection::~PgConnection() {
    PQfinish(m_conn);
}

PgConnection::PgConnection(PgConnection&& other) noexcept
    : m_conn(std::exchange(other.m_conn, nullptr)),
      m_redacted_uri(std::move(other.m_redacted_uri)),
      m_secrets(std::move(other.m_secrets)),
      m_timeout_seconds(other.m_timeout_seconds) {}

PgConnection& PgConnection::operator=(PgConnection&& other) noexcept {
    if (this != &other) {
        PQfinish(m_conn);
        m_conn = std::exchange(other.m_conn, nullptr);
        m_redacted_uri = std::move(other.m_redacted_uri);
        m_secrets = std::move(other.m_secrets);
        m_timeout_seconds = other.m_timeout_seconds;
    }
    return *this;
}

PgConnection PgConnection::connect(const std::string& uri, double timeout_seconds) {
    // libpq's connect_timeout counts whole seconds (at least 2, 0 for none) and only limits its
    // blocking calls; this side's deadline (wait_connected) is the one callers see.
    const std::string libpq_timeout =
        timeout_seconds > 0 ? std::to_string(std::max(2, int(std::ceil(timeout_seconds)))) : "0";
    // A store across a dead network (a partition, a host gone) never answers, and the kernel's
    // own limits would hold a statement for minutes (about 15 of retransmissions, tcp_retries2)
    // or, for an answer that never comes, hours (keepalive after 2 h idle), with the store's
    // connection and a worker's unit waiting on it. So: data left unacknowledged for 10 s ends
    // the connection (tcp_user_timeout, ms); a connection silent for 5 s is probed every 2 s
    // (keepalives), which catches a statement that was delivered but whose answer is lost, and
    // Linux ends a probed connection once tcp_user_timeout passes without an acknowledgement, so
    // a dead peer is found within about 11 s either way. A slow statement is not cut: the
    // server's kernel acknowledges data and probes while PostgreSQL works. 10 s is a third of
    // the default 30 s lease and long next to the retransmissions of a LAN's brief loss
    // (a few hundred ms).
    // Entries before the expanded dbname can be overridden by the URI, those after cannot.
    const char* keys[] = {"application_name", "tcp_user_timeout",    "keepalives",
                          "keepalives_idle",  "keepalives_interval", "keepalives_count",
                          "dbname",           "connect_timeout",     nullptr};
    const char* values[] = {"mist", "10000", "1", "5", "2", "3", uri.c_str(), libpq_timeout.c_str(),
                            nullptr};
    PgConnection conn(PQconnectStartParams(keys, values, 1), redact_store_uri(uri),
                      uri_secrets(uri), timeout_seconds);
    if (!conn.m_conn)
        throw PgError("cannot connect to PostgreSQL at " + conn.m_redacted_uri + ": out of memory",
                      "", true);
    PQsetNoticeReceiver(conn.m_conn, log_notice, nullptr);
    conn.wait_connected(false);
    return conn;
}

void PgConnection::wait_connected(bool resetting) {
    const bool limited = m_timeout_seconds > 0;
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(limited ? m_timeout_seconds : 0.0));
    auto fail = [&](const std::string& why) {
        return error("cannot connect to PostgreSQL at " + m_redacted_uri + ": " + why, "");
    };
    if (PQstatus(m_conn) == CONNECTION_BAD) throw fail(one_line(PQerrorMessage(m_conn)));
    // libpq's asynchronous connect: start as if the last poll had asked to write.
    PostgresPollingStatusType st = PGRES_POLLING_WRITING;
    while (st != PGRES_POLLING_OK) {
        if (st == PGRES_POLLING_FAILED) throw fail(one_line(PQerrorMessage(m_conn)));
        pollfd pfd{PQsocket(m_conn), short(st == PGRES_POLLING_READING ? POLLIN : POLLOUT), 0};
        for (;;) {
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
            if (limited && Clock::now() >= deadline)
                throw fail("no answer within " + format_seconds(m_timeout_seconds) + " s");
            const int r = poll(&pfd, 1, limited ? int(std::max<int64_t>(left.count(), 1)) : -1);
            if (r > 0) break;
            if (r < 0 && errno != EINTR) throw fail(std::string("poll: ") + std::strerror(errno));
        }
        st = resetting ? PQresetPoll(m_conn) : PQconnectPoll(m_conn);
    }
}

bool PgConnection::ok() const {
    return m_conn && PQstatus(m_conn) == CONNECTION_OK;
}

bool PgConnection::in_transaction() const {
    if (!m_conn) return false;
    const PGTransactionStatusType s = PQtransactionStatus(m_conn);
    return s == PQTRANS_INTRANS || s == PQTRANS_INERROR;
}

void PgConnection::reset() {
    if (!m_conn) throw error("PostgreSQL: not connected", "");
    if (!PQresetStart(m_conn))
        throw error("cannot reconnect to PostgreSQL at " + m_redacted_uri + ": " +
                        one_line(PQerrorMessage(m_conn)),
                    "");
    wait_connected(true);
}

PgError PgConnection::error(const std::string& what, std::string sqlstate) const {
    const bool lost = !ok() || lost_sqlstate(sqlstate);
    return PgError(scrub(what, m_secrets), std::move(sqlstate), lost);
}

PgResult PgConnection::results(bool sent) {
    if (!sent) throw error("PostgreSQL: " + one_line(PQerrorMessage(m_conn)), "");
    // Results one by one rather than PQexec's last one: when the server ends the session it
    // sends its error (with the SQLSTATE, e.g. 57P01) before closing, and libpq's "server closed
    // the connection" comes after it.
    PgResult last(nullptr), failed(nullptr);
    while (pg_result* raw = PQgetResult(m_conn)) {
        PgResult r(raw);
        switch (PQresultStatus(raw)) {
            case PGRES_COMMAND_OK:
            case PGRES_TUPLES_OK:
            case PGRES_EMPTY_QUERY:
                if (!failed.raw()) last = std::move(r);
                break;
            case PGRES_COPY_IN:
            case PGRES_COPY_OUT:
            case PGRES_COPY_BOTH:
                end_copy(PQresultStatus(raw));
                throw error("PostgreSQL: COPY is not supported by PgConnection", "");
            default:
                if (!failed.raw()) failed = std::move(r);
                break;
        }
    }
    if (const pg_result* raw = failed.raw()) {
        const char* state = PQresultErrorField(raw, PG_DIAG_SQLSTATE);
        const char* primary = PQresultErrorField(raw, PG_DIAG_MESSAGE_PRIMARY);
        const char* detail = PQresultErrorField(raw, PG_DIAG_MESSAGE_DETAIL);
        std::string sqlstate = state ? state : "";
        std::string what = "PostgreSQL";
        if (!sqlstate.empty()) what += " " + sqlstate;
        what += ": ";
        what += primary ? one_line(primary) : one_line(PQresultErrorMessage(raw));
        if (detail) what += " (" + one_line(detail) + ")";
        throw error(what, std::move(sqlstate));
    }
    if (!last.raw()) throw error("PostgreSQL: no result: " + one_line(PQerrorMessage(m_conn)), "");
    return last;
}

void PgConnection::end_copy(int status) {
    // The server waits for COPY data (IN) or sends it (OUT) before it takes another statement:
    // abort the one, drain the other, then drop the results that remain.
    if (status == PGRES_COPY_IN) {
        PQputCopyEnd(m_conn, "COPY is not supported by PgConnection");
    } else if (status == PGRES_COPY_OUT) {
        char* row = nullptr;
        while (PQgetCopyData(m_conn, &row, 0) >= 0) PQfreemem(std::exchange(row, nullptr));
    } else {
        // Replication's COPY BOTH has no way back to statements: drop the connection.
        PQfinish(std::exchange(m_conn, nullptr));
        return;
    }
    while (PGresult* r = PQgetResult(m_conn)) PQclear(r);
}

PgResult PgConnection::exec(const std::string& sql) {
    if (!m_conn) throw PgError("PostgreSQL: not connected", "", true);
    return results(PQsendQuery(m_conn, sql.c_str()) == 1);
}

PgResult PgConnection::exec_params(const std::string& sql, const std::vector<PgParam>& params) {
    if (!m_conn) throw PgError("PostgreSQL: not connected", "", true);
    const size_t n = params.size();
    std::vector<Oid> types(n, 0);  // 0: the server infers the type from the statement
    std::vector<const char*> values(n, nullptr);
    std::vector<int> lengths(n, 0), formats(n, 0);
    for (size_t i = 0; i < n; ++i) {
        const PgParam& p = params[i];
        switch (p.kind()) {
            case PgParam::Kind::Null:
                break;
            case PgParam::Kind::Text:
                values[i] = p.value().c_str();
                break;
            case PgParam::Kind::Int64:
                types[i] = kInt8Oid;
                values[i] = p.value().c_str();
                break;
            case PgParam::Kind::Float64:
                types[i] = kFloat8Oid;
                values[i] = p.value().c_str();
                break;
            case PgParam::Kind::Bytes:
                if (p.value().size() > size_t(std::numeric_limits<int>::max()))
                    throw PgError(
                        "PostgreSQL: parameter $" + std::to_string(i + 1) + " is larger than 2 GiB",
                        "", false);
                types[i] = kByteaOid;
                values[i] = p.value().data();
                lengths[i] = int(p.value().size());
                formats[i] = 1;
                break;
        }
    }
    return results(PQsendQueryParams(m_conn, sql.c_str(), int(n), types.data(), values.data(),
                                     lengths.data(), formats.data(), 0) == 1);
}

// ---------------------------------------------------------------- helpers

std::string redact_store_uri(const std::string& uri) {
    std::string out = uri;
    std::vector<PasswordSpan> spans = password_spans(uri);
    // From the end, so that the earlier offsets stay valid.
    std::sort(spans.begin(), spans.end(),
              [](const PasswordSpan& a, const PasswordSpan& b) { return a.begin > b.begin; });
    for (const PasswordSpan& s : spans) out.replace(s.begin, s.end - s.begin, "***");
    return out;
}

void pg_commit(PgConnection& conn) {
    const PgResult r = conn.exec("COMMIT");
    if (r.command_status() == "ROLLBACK")
        throw PgError(
            "PostgreSQL 25P02: the transaction was aborted by an earlier error and "
            "rolled back",
            "25P02", false);
}

void pg_rollback_quietly(PgConnection& conn) noexcept {
    if (!conn.ok()) return;
    try {
        conn.exec("ROLLBACK");
    } catch (const std::exception& e) {
        spdlog::debug("postgresql: ROLLBACK after an error failed: {}", e.what());
    }
}

PgConnection connect_with_backoff(const std::string& uri, const std::function<bool()>& keep_trying,
                                  const PgBackoff& backoff) {
    thread_local std::minstd_rand rng{std::random_device{}()};
    const std::string redacted = redact_store_uri(uri);
    double delay = backoff.first_delay_s;
    for (int attempt = 1;; ++attempt) {
        try {
            PgConnection conn = PgConnection::connect(uri, backoff.connect_timeout_s);
            if (attempt > 1)
                spdlog::info("store: connected to {} after {} attempts", redacted, attempt);
            return conn;
        } catch (const PgError& e) {
            if (!keep_trying()) throw;
            const double wait = std::uniform_real_distribution<double>(delay / 2, delay)(rng);
            if ((attempt & (attempt - 1)) == 0)
                spdlog::warn("store: {} (attempt {}); next attempt in {} ms", e.what(), attempt,
                             int(wait * 1000));
            const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(wait));
            while (Clock::now() < until) {
                if (!keep_trying()) throw;
                std::this_thread::sleep_for(
                    std::min<Clock::duration>(until - Clock::now(), std::chrono::milliseconds(50)));
            }
            delay = std::min(delay * 2, backoff.max_delay_s);
        }
    }
}

PgConnection connect_farm_session(const std::string& uri, double timeout_seconds) {
    PgConnection c = PgConnection::connect(uri, timeout_seconds);
    // The client side's limits (connect() above), mirrored on the server's socket; and a
    // transaction left open by a client that vanished mid-way is ended after 30 s (every store
    // transaction takes milliseconds).
    c.exec(
        "SET tcp_keepalives_idle = 5; SET tcp_keepalives_interval = 2;"
        " SET tcp_keepalives_count = 3; SET tcp_user_timeout = 10000;"
        " SET idle_in_transaction_session_timeout = 30000");
    return c;
}

}  // namespace mist::server
