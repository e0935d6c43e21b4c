// server/store/pg_connection.h against a real PostgreSQL server (tests/farm/support/pg_server.h):
// statements and parameters, bytea, transactions, errors and their SQLSTATE, a server crash and
// reconnecting, connection timeouts, and credentials (URI, PGPASSWORD, PGPASSFILE, redaction).
#include "server/store/pg_connection.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <thread>

#include "tests/farm/support/pg_server.h"

namespace mist::test {
namespace {

using server::connect_with_backoff;
using server::PgBackoff;
using server::PgConnection;
using server::PgError;
using server::PgParam;
using server::redact_store_uri;
using server::with_transaction;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Sets (or unsets, with nullopt) an environment variable for one scope.
class ScopedEnv {
  public:
    ScopedEnv(std::string name, const std::optional<std::string>& value) : m_name(std::move(name)) {
        if (const char* old = std::getenv(m_name.c_str())) m_old = old;
        if (value)
            setenv(m_name.c_str(), value->c_str(), 1);
        else
            unsetenv(m_name.c_str());
    }
    ~ScopedEnv() {
        if (m_old)
            setenv(m_name.c_str(), m_old->c_str(), 1);
        else
            unsetenv(m_name.c_str());
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

  private:
    std::string m_name;
    std::optional<std::string> m_old;
};

/// A TCP listener on 127.0.0.1 that never accepts: connections complete in the kernel's backlog,
/// then nothing answers libpq's startup packet.
class SilentListener {
  public:
    SilentListener() {
        m_fd = socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        if (m_fd < 0 || bind(m_fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
            listen(m_fd, 8) != 0 || getsockname(m_fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
            throw std::runtime_error("SilentListener: socket setup failed");
        m_port = ntohs(a.sin_port);
    }
    ~SilentListener() { close(m_fd); }
    int port() const { return m_port; }

  private:
    int m_fd = -1;
    int m_port = 0;
};

/// A port with nothing listening on it (bound, then closed).
int closed_port() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    close(fd);
    return ntohs(a.sin_port);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
        s.replace(p, from.size(), to);
    return s;
}

class PgConnectionTest : public ::testing::Test {
  protected:
    void SetUp() override { server.start(); }
    PgConnection connect() { return PgConnection::connect(server.uri(), 5); }
    PgServer server;
};

// ---------------------------------------------------------------- statements

TEST_F(PgConnectionTest, ConnectsOverTcpAndTheSocket) {
    PgConnection tcp = connect();
    EXPECT_TRUE(tcp.ok());
    EXPECT_EQ(tcp.exec("SELECT 1").int64(0, 0), 1);
    EXPECT_EQ(tcp.exec("SELECT current_setting('application_name')").text(0, 0), "mist");
    EXPECT_EQ(tcp.exec("SELECT current_database()").text(0, 0), server.database());
    EXPECT_EQ(tcp.redacted_uri().find(server.password()), std::string::npos) << tcp.redacted_uri();

    PgConnection local = PgConnection::connect(server.socket_uri(), 5);
    EXPECT_EQ(local.exec("SELECT current_user").text(0, 0), server.user());
    // The URI's own application_name wins over mist's.
    PgConnection named = PgConnection::connect(server.uri() + "?application_name=worker-3", 5);
    EXPECT_EQ(named.exec("SHOW application_name").text(0, 0), "worker-3");

    PgConnection moved = std::move(tcp);
    EXPECT_TRUE(moved.ok());
    EXPECT_FALSE(tcp.ok());  // NOLINT(bugprone-use-after-move): moved-from is "not connected"
    try {
        tcp.exec("SELECT 1");
        FAIL() << "a moved-from connection ran a statement";
    } catch (const PgError& e) {
        EXPECT_TRUE(e.connection_lost);
    }
}

TEST_F(PgConnectionTest, ParametersOfEachTypeRoundTrip) {
    PgConnection conn = connect();
    const std::string text = "h\xc3\xa9llo 'quoted' \"double\" \\ back";
    const auto r = conn.exec_params(
        "SELECT $1::text, $2::bigint, $3::bigint, $4::int, $5::float8, $6::text IS NULL, $7, $8",
        {text, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max(), 7, 0.1,
         nullptr, "", nullptr});
    ASSERT_EQ(r.rows(), 1);
    ASSERT_EQ(r.columns(), 8);
    EXPECT_EQ(r.text(0, 0), text);
    EXPECT_EQ(r.int64(0, 1), std::numeric_limits<int64_t>::min());
    EXPECT_EQ(r.int64(0, 2), std::numeric_limits<int64_t>::max());
    EXPECT_EQ(r.int64(0, 3), 7);
    EXPECT_EQ(r.float64(0, 4), 0.1);
    EXPECT_EQ(r.text(0, 5), "t");
    EXPECT_FALSE(r.is_null(0, 6));  // the empty string is not NULL
    EXPECT_EQ(r.text(0, 6), "");
    EXPECT_TRUE(r.is_null(0, 7));
    EXPECT_THROW(r.text(0, 7), PgError);
    EXPECT_THROW(r.is_null(1, 0), std::out_of_range);
    EXPECT_THROW(r.is_null(0, 8), std::out_of_range);
    EXPECT_EQ(r.column("int8"), 1);  // a cast's column is named after its type; the first wins

    // Doubles keep every bit through float8: shortest round-trip text both ways.
    const double values[] = {0.1,
                             -0.0,
                             1e-310,  // subnormal
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             1.0 / 3.0};
    for (double v : values) {
        const double back = conn.exec_params("SELECT $1::float8", {v}).float64(0, 0);
        EXPECT_EQ(back, v) << v;
        EXPECT_EQ(std::signbit(back), std::signbit(v)) << v;
    }
    EXPECT_TRUE(std::isnan(
        conn.exec_params("SELECT $1", {std::numeric_limits<double>::quiet_NaN()}).float64(0, 0)));

    // Table round trip with affected_rows and the command tag.
    conn.exec("CREATE TABLE t (id bigint PRIMARY KEY, name text, score float8)");
    const auto ins = conn.exec_params("INSERT INTO t VALUES ($1, $2, $3), ($4, $5, $6)",
                                      {int64_t(1), "a", 1.5, int64_t(2), nullptr, nullptr});
    EXPECT_EQ(ins.affected_rows(), 2);
    EXPECT_EQ(ins.command_status(), "INSERT 0 2");
    EXPECT_EQ(conn.exec_params("UPDATE t SET score = $1 WHERE id > $2", {2.5, 0}).affected_rows(),
              2);
    const auto sel = conn.exec("SELECT id, name, score FROM t ORDER BY id");
    ASSERT_EQ(sel.rows(), 2);
    EXPECT_EQ(sel.int64(1, sel.column("id")), 2);
    EXPECT_TRUE(sel.is_null(1, sel.column("name")));
    EXPECT_EQ(sel.float64(1, sel.column("score")), 2.5);
    EXPECT_EQ(conn.exec("CREATE INDEX ON t (name)").affected_rows(), 0);
}

TEST_F(PgConnectionTest, ByteaRoundTripOfOneMegabyteWithZeroBytes) {
    PgConnection conn = connect();
    std::string data(1 << 20, '\0');
    std::mt19937 rng(7);
    for (size_t i = 0; i < data.size(); ++i) data[i] = char(rng() & 0xff);
    std::fill(data.begin() + 1000, data.begin() + 5000, '\0');  // a run of zeros
    data[0] = '\0';
    data.back() = '\0';

    conn.exec("CREATE TABLE blobs (id int PRIMARY KEY, data bytea NOT NULL)");
    conn.exec_params("INSERT INTO blobs VALUES ($1, $2)", {1, PgParam::bytes(data)});
    const auto r = conn.exec("SELECT data, length(data), md5(data) FROM blobs WHERE id = 1");
    EXPECT_EQ(r.int64(0, 1), int64_t(data.size()));
    const std::string back = r.bytes(0, 0);
    ASSERT_EQ(back.size(), data.size());
    EXPECT_TRUE(back == data) << "the bytes differ";

    // Empty bytes are not NULL; bytes from a pointer and size.
    const unsigned char raw[] = {0, 255, 0, 1};
    const auto r2 = conn.exec_params("SELECT $1::bytea, $2::bytea, length($2)",
                                     {PgParam::bytes(""), PgParam::bytes(raw, sizeof raw)});
    EXPECT_FALSE(r2.is_null(0, 0));
    EXPECT_EQ(r2.bytes(0, 0), "");
    EXPECT_EQ(r2.bytes(0, 1), std::string("\0\xff\0\x01", 4));
    EXPECT_EQ(r2.int64(0, 2), 4);
}

// ---------------------------------------------------------------- transactions and errors

TEST_F(PgConnectionTest, TransactionCommitsOrRollsBackOnException) {
    PgConnection conn = connect();
    conn.exec("CREATE TABLE jobs (id int PRIMARY KEY)");
    const int64_t n = with_transaction(conn, [](PgConnection& c) {
        c.exec("INSERT INTO jobs VALUES (1)");
        return c.exec("SELECT count(*) FROM jobs").int64(0, 0);
    });
    EXPECT_EQ(n, 1);

    EXPECT_THROW(with_transaction(conn,
                                  [](PgConnection& c) {
                                      c.exec("INSERT INTO jobs VALUES (2)");
                                      throw std::runtime_error("the caller's own failure");
                                  }),
                 std::runtime_error);
    EXPECT_EQ(conn.exec("SELECT count(*) FROM jobs").int64(0, 0), 1);

    // An SQL error inside: the transaction is rolled back, the PgError comes out.
    try {
        with_transaction(conn, [](PgConnection& c) {
            c.exec("INSERT INTO jobs VALUES (3)");
            c.exec("INSERT INTO jobs VALUES (1)");  // duplicate key
        });
        FAIL() << "no PgError";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "23505") << e.what();
    }
    EXPECT_EQ(conn.exec("SELECT count(*) FROM jobs").int64(0, 0), 1);
    EXPECT_EQ(conn.exec("SELECT 'idle'").text(0, 0), "idle");  // not left inside a transaction

    // An error the callback swallowed still aborts the transaction: COMMIT reports it.
    try {
        with_transaction(conn, [](PgConnection& c) {
            c.exec("INSERT INTO jobs VALUES (4)");
            try {
                c.exec("SELECT * FROM no_such_table");
            } catch (const PgError&) {
            }
        });
        FAIL() << "COMMIT of an aborted transaction did not throw";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "25P02") << e.what();
        EXPECT_FALSE(e.connection_lost);
    }
    EXPECT_EQ(conn.exec("SELECT count(*) FROM jobs").int64(0, 0), 1);
}

TEST_F(PgConnectionTest, SqlErrorCarriesSqlstateAndKeepsTheConnection) {
    PgConnection conn = connect();
    try {
        conn.exec("SELECT * FROM no_such_table");
        FAIL() << "no PgError";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "42P01");
        EXPECT_FALSE(e.connection_lost);
        EXPECT_NE(std::string(e.what()).find("no_such_table"), std::string::npos) << e.what();
    }
    try {
        conn.exec_params("SELECT $1::int", {"not a number"});
        FAIL() << "no PgError";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "22P02") << e.what();
        EXPECT_FALSE(e.connection_lost);
    }
    EXPECT_TRUE(conn.ok());
    EXPECT_EQ(conn.exec("SELECT 2").int64(0, 0), 2);

    // Reading a value as the wrong type is this side's error: no SQLSTATE.
    const auto r = conn.exec("SELECT 'abc', '1.5x'");
    try {
        r.int64(0, 0);
        FAIL() << "no PgError";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "");
        EXPECT_FALSE(e.connection_lost);
    }
    EXPECT_THROW(r.float64(0, 1), PgError);
}

TEST_F(PgConnectionTest, TerminatedSessionIsLostButATimeoutIsNot) {
    PgConnection conn = connect();
    // A statement cancelled by statement_timeout (57014) leaves the session usable.
    conn.exec("SET statement_timeout = 100");
    try {
        conn.exec("SELECT pg_sleep(5)");
        FAIL() << "statement_timeout did not cancel the statement";
    } catch (const PgError& e) {
        EXPECT_EQ(e.sqlstate, "57014") << e.what();
        EXPECT_FALSE(e.connection_lost);
    }
    conn.exec("SET statement_timeout = 0");
    EXPECT_EQ(conn.exec("SELECT 5").int64(0, 0), 5);

    // An administrator ends the session in the middle of a statement (57P01).
    const int64_t pid = conn.exec("SELECT pg_backend_pid()").int64(0, 0);
    std::optional<PgError> seen;
    std::thread sleeper([&] {
        try {
            conn.exec("SELECT pg_sleep(10)");
        } catch (const PgError& e) {
            seen = e;
        }
    });
    PgConnection admin = PgConnection::connect(server.socket_uri(), 5);
    const auto t0 = std::chrono::steady_clock::now();
    while (admin.exec_params("SELECT 1 FROM pg_stat_activity WHERE pid = $1 AND state = 'active'",
                             {pid})
                   .rows() == 0 &&
           seconds_since(t0) < 5)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    admin.exec_params("SELECT pg_terminate_backend($1::int)", {pid});
    sleeper.join();
    ASSERT_TRUE(seen.has_value()) << "pg_sleep was not interrupted";
    EXPECT_EQ(seen->sqlstate, "57P01") << seen->what();
    EXPECT_TRUE(seen->connection_lost);
}

/// The TCP options that bound how long a dead peer goes unnoticed, read off this process's socket
/// connected to 127.0.0.1:`port` (nullopt when there is none).
struct TcpLimits {
    int user_timeout_ms = -1, keepalive = -1, idle_s = -1, interval_s = -1, count = -1;
};
std::optional<TcpLimits> tcp_limits_of_socket_to(int port) {
    for (int fd = 0; fd < 1024; ++fd) {
        sockaddr_in peer{};
        socklen_t len = sizeof peer;
        if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &len) != 0 ||
            peer.sin_family != AF_INET || ntohs(peer.sin_port) != port)
            continue;
        TcpLimits t;
        const auto get = [fd](int level, int name, int& out) {
            socklen_t n = sizeof out;
            if (getsockopt(fd, level, name, &out, &n) != 0) out = -1;
        };
        get(IPPROTO_TCP, TCP_USER_TIMEOUT, t.user_timeout_ms);
        get(SOL_SOCKET, SO_KEEPALIVE, t.keepalive);
        get(IPPROTO_TCP, TCP_KEEPIDLE, t.idle_s);
        get(IPPROTO_TCP, TCP_KEEPINTVL, t.interval_s);
        get(IPPROTO_TCP, TCP_KEEPCNT, t.count);
        return t;
    }
    return std::nullopt;
}

// A partitioned network fails a statement in about 10 s instead of the kernel's minutes
// (tests/farm/partition_test.cpp shows it); a URI's own values win.
TEST_F(PgConnectionTest, TcpLimitsAreSetUnlessTheUriSetsItsOwn) {
    {
        PgConnection conn = connect();
        const std::optional<TcpLimits> t = tcp_limits_of_socket_to(server.port());
        ASSERT_TRUE(t.has_value()) << "no socket to port " << server.port();
        EXPECT_EQ(t->user_timeout_ms, 10000);
        EXPECT_EQ(t->keepalive, 1);
        EXPECT_EQ(t->idle_s, 5);
        EXPECT_EQ(t->interval_s, 2);
        EXPECT_EQ(t->count, 3);
    }
    PgConnection own = PgConnection::connect(
        server.uri() + "?tcp_user_timeout=30000&keepalives_idle=60&keepalives_count=9", 5);
    EXPECT_EQ(own.exec("SELECT 1").int64(0, 0), 1);
    const std::optional<TcpLimits> t = tcp_limits_of_socket_to(server.port());
    ASSERT_TRUE(t.has_value()) << "no socket to port " << server.port();
    EXPECT_EQ(t->user_timeout_ms, 30000);
    EXPECT_EQ(t->idle_s, 60);
    EXPECT_EQ(t->count, 9);
    EXPECT_EQ(t->interval_s, 2);
}

// ---------------------------------------------------------------- crashes and reconnecting

TEST_F(PgConnectionTest, RestartImmediateLosesTheConnectionAndBackoffReconnects) {
    PgConnection conn = connect();
    conn.exec("CREATE TABLE kept (v int); INSERT INTO kept VALUES (42)");
    server.restart_immediate();
    try {
        conn.exec("SELECT 1");
        FAIL() << "a statement after the crash worked";
    } catch (const PgError& e) {
        EXPECT_TRUE(e.connection_lost) << e.what() << " (sqlstate " << e.sqlstate << ")";
    }
    EXPECT_FALSE(conn.ok());

    const auto t0 = std::chrono::steady_clock::now();
    PgConnection again = connect_with_backoff(server.uri(), [&] { return seconds_since(t0) < 10; });
    EXPECT_EQ(again.exec("SELECT v FROM kept").int64(0, 0), 42);
    // The broken connection itself comes back with reset().
    conn.reset();
    EXPECT_TRUE(conn.ok());
    EXPECT_EQ(conn.exec("SELECT 3").int64(0, 0), 3);
}

TEST_F(PgConnectionTest, BackoffWaitsForTheServerToComeBack) {
    server.stop();
    std::thread restarter([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(400));
        server.start();
    });
    std::atomic<int> asked{0};
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<PgConnection> conn;
    try {
        conn = connect_with_backoff(server.uri(), [&] {
            ++asked;
            return seconds_since(t0) < 15;
        });
    } catch (...) {
        restarter.join();
        throw;
    }
    restarter.join();
    const double took = seconds_since(t0);
    EXPECT_GE(took, 0.3);
    EXPECT_LT(took, 5);
    EXPECT_GT(asked.load(), 1);
    EXPECT_EQ(conn->exec("SELECT 4").int64(0, 0), 4);
}

TEST_F(PgConnectionTest, KillHardThenStartKeepsCommittedRows) {
    PgConnection conn = connect();
    conn.exec("CREATE TABLE kept (v int)");
    with_transaction(conn, [](PgConnection& c) { c.exec("INSERT INTO kept VALUES (7)"); });
    server.kill_hard();
    EXPECT_THROW(conn.exec("SELECT 1"), PgError);
    server.start();
    PgConnection again = connect();
    EXPECT_EQ(again.exec("SELECT v FROM kept").int64(0, 0), 7);
}

// ---------------------------------------------------------------- connection failures

TEST(PgConnectionFailure, ClosedPortFailsFastWithAClearMessage) {
    const int port = closed_port();
    const std::string uri =
        "postgresql://mist:hunter2secret@127.0.0.1:" + std::to_string(port) + "/farm";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        PgConnection::connect(uri, 3);
        FAIL() << "connected to a closed port";
    } catch (const PgError& e) {
        const std::string what = e.what();
        EXPECT_LT(seconds_since(t0), 1.0);
        EXPECT_TRUE(e.connection_lost);
        EXPECT_EQ(e.sqlstate, "");
        EXPECT_NE(what.find("postgresql://mist:***@127.0.0.1:" + std::to_string(port) + "/farm"),
                  std::string::npos)
            << what;
        EXPECT_NE(what.find("refused"), std::string::npos) << what;
        EXPECT_EQ(what.find("hunter2secret"), std::string::npos) << what;
    }
}

TEST(PgConnectionFailure, ConnectTimeoutIsHonoured) {
    SilentListener silent;
    const std::string uri =
        "postgresql://mist:pw@127.0.0.1:" + std::to_string(silent.port()) + "/farm";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        PgConnection::connect(uri, 0.5);
        FAIL() << "connected to a listener that never answers";
    } catch (const PgError& e) {
        const double took = seconds_since(t0);
        // Below libpq's own 2 s minimum: this side's deadline ended the wait.
        EXPECT_GE(took, 0.45);
        EXPECT_LT(took, 1.5);
        EXPECT_NE(std::string(e.what()).find("no answer within 0.5 s"), std::string::npos)
            << e.what();
        EXPECT_TRUE(e.connection_lost);
    }
}

TEST(PgConnectionFailure, BadUriIsAClearErrorWithoutThePassword) {
    // libpq quotes the token it cannot decode: the password, here.
    try {
        PgConnection::connect("postgresql://mist:sec%zzret@127.0.0.1:1/farm", 2);
        FAIL() << "a malformed URI connected";
    } catch (const PgError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("percent-encoded"), std::string::npos) << what;
        EXPECT_EQ(what.find("sec%zzret"), std::string::npos) << what;
        EXPECT_EQ(what.find("zzret"), std::string::npos) << what;
    }
    try {
        PgConnection::connect("postgresql://127.0.0.1:notaport/farm", 2);
        FAIL() << "a bad port connected";
    } catch (const PgError& e) {
        EXPECT_NE(std::string(e.what()).find("notaport"), std::string::npos) << e.what();
    }
}

TEST(PgConnectionFailure, BackoffGivesUpWhenToldTo) {
    const std::string uri =
        "postgresql://mist:pw@127.0.0.1:" + std::to_string(closed_port()) + "/farm";
    const auto t0 = std::chrono::steady_clock::now();
    int asked = 0;
    try {
        connect_with_backoff(uri, [&] {
            ++asked;
            return seconds_since(t0) < 0.3;
        });
        FAIL() << "connected to a closed port";
    } catch (const PgError& e) {
        EXPECT_TRUE(e.connection_lost);
    }
    EXPECT_LT(seconds_since(t0), 1.0);
    EXPECT_GT(asked, 2);  // retried, and asked during the waits
}

// ---------------------------------------------------------------- credentials

TEST_F(PgConnectionTest, WrongPasswordIsRejectedWithoutShowingIt) {
    const std::string wrong = "Not-The-Password-7x";
    const std::string uri = replace_all(server.uri(), server.password(), wrong);
    try {
        PgConnection::connect(uri, 5);
        FAIL() << "connected with a wrong password";
    } catch (const PgError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("password authentication failed"), std::string::npos) << what;
        EXPECT_EQ(what.find(wrong), std::string::npos) << what;
        EXPECT_EQ(what.find(server.password()), std::string::npos) << what;
        EXPECT_NE(what.find(":***@"), std::string::npos) << what;
        EXPECT_TRUE(e.connection_lost);
    }
    // No password at all over TCP: refused too.
    ScopedEnv no_env("PGPASSWORD", std::nullopt);
    ScopedEnv no_file("PGPASSFILE", "/nonexistent/pgpass");
    try {
        PgConnection::connect(server.uri_without_password(), 5);
        FAIL() << "connected without a password";
    } catch (const PgError& e) {
        EXPECT_NE(std::string(e.what()).find("no password supplied"), std::string::npos)
            << e.what();
    }
}

TEST_F(PgConnectionTest, PercentEncodedPasswordConnectsAndStaysHidden) {
    const std::string odd = "p@ss:w/rd?&=% x'y";
    PgConnection admin = PgConnection::connect(server.socket_uri(), 5);
    admin.exec("CREATE ROLE odd LOGIN PASSWORD 'p@ss:w/rd?&=% x''y'");
    const std::string encoded = "p%40ss%3Aw%2Frd%3F%26%3D%25%20x%27y";
    const std::string base =
        "postgresql://odd:" + encoded + "@127.0.0.1:" + std::to_string(server.port()) + "/";
    PgConnection conn = PgConnection::connect(base + server.database(), 5);
    EXPECT_EQ(conn.exec("SELECT current_user").text(0, 0), "odd");
    EXPECT_EQ(conn.redacted_uri(), "postgresql://odd:***@127.0.0.1:" +
                                       std::to_string(server.port()) + "/" + server.database());
    try {
        PgConnection::connect(base + "no_such_db", 5);
        FAIL() << "connected to a missing database";
    } catch (const PgError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no_such_db"), std::string::npos) << what;
        EXPECT_EQ(what.find(odd), std::string::npos) << what;
        EXPECT_EQ(what.find(encoded), std::string::npos) << what;
    }
}

TEST_F(PgConnectionTest, PasswordFromPgpasswordEnvironment) {
    ScopedEnv file("PGPASSFILE", "/nonexistent/pgpass");
    const char* before = std::getenv("PGPASSWORD");
    const std::optional<std::string> had =
        before ? std::optional<std::string>(before) : std::nullopt;
    {
        ScopedEnv env("PGPASSWORD", server.password());
        PgConnection conn = PgConnection::connect(server.uri_without_password(), 5);
        EXPECT_EQ(conn.exec("SELECT current_user").text(0, 0), server.user());
        // An error message does not show PGPASSWORD's value either.
        try {
            conn.exec_params("SELECT $1::int", {server.password()});
            FAIL() << "no PgError";
        } catch (const PgError& e) {
            EXPECT_EQ(std::string(e.what()).find(server.password()), std::string::npos) << e.what();
        }
    }
    const char* after = std::getenv("PGPASSWORD");
    EXPECT_EQ(after ? std::optional<std::string>(after) : std::nullopt, had);  // restored
}

TEST_F(PgConnectionTest, PasswordFromPgpassfile) {
    ScopedEnv env("PGPASSWORD", std::nullopt);
    const std::string path = server.socket_dir().string() + "/client.pgpass";
    {
        std::ofstream out(path);
        // host:port:database:user:password; ':' and '\' escaped with '\'.
        out << "127.0.0.1:" << server.port() << ":" << server.database() << ":" << server.user()
            << ":" << replace_all(replace_all(server.password(), "\\", "\\\\"), ":", "\\:") << "\n";
    }
    chmod(path.c_str(), 0600);  // libpq ignores a password file others can read
    ScopedEnv file("PGPASSFILE", path);
    PgConnection conn = PgConnection::connect(server.uri_without_password(), 5);
    EXPECT_EQ(conn.exec("SELECT current_user").text(0, 0), server.user());
}

TEST(RedactStoreUri, RemovesThePasswordWhereverItIsGiven) {
    const std::pair<std::string, std::string> cases[] = {
        {"postgresql://mist:secret@db.example:5432/farm?sslmode=require",
         "postgresql://mist:***@db.example:5432/farm?sslmode=require"},
        {"postgres://mist:secret@db/farm", "postgres://mist:***@db/farm"},
        {"postgresql://mist:p%40ss%3Aw%2Frd@db/farm", "postgresql://mist:***@db/farm"},
        // Unencoded '@' and '/' in a password (libpq misreads it, the log line must not show it).
        {"postgresql://mist:p@ss/wd@db/farm", "postgresql://mist:***@db/farm"},
        {"postgresql://mist:secret@h1:5432,h2:5433/farm",
         "postgresql://mist:***@h1:5432,h2:5433/farm"},
        {"postgresql://mist:secret@db/farm?application_name=a@b",
         "postgresql://mist:***@db/farm?application_name=a@b"},
        {"postgresql://db/farm?user=mist&password=secret&sslmode=require",
         "postgresql://db/farm?user=mist&password=***&sslmode=require"},
        {"postgresql://u:one@db/farm?password=two", "postgresql://u:***@db/farm?password=***"},
        {"host=db port=5432 password=secret dbname=farm",
         "host=db port=5432 password=*** dbname=farm"},
        {"host=db password='se cr\\'et' dbname=farm", "host=db password=*** dbname=farm"},
        {"password = secret host=db", "password = *** host=db"},
        {"host=db password=sec\\ ret", "host=db password=***"},
    };
    for (const auto& [uri, want] : cases) EXPECT_EQ(redact_store_uri(uri), want) << uri;
}

TEST(RedactStoreUri, LeavesUrisWithoutPasswordAsTheyAre) {
    for (const std::string uri :
         {"postgresql://mist@db/farm", "postgresql://db:5432/farm?sslmode=require",
          "postgresql:///farm?host=/tmp/mist-pg.abc&port=5433&user=mist",
          "postgresql://mist:@db/farm", "host=db user=mist dbname=farm", "farm", ""})
        EXPECT_EQ(redact_store_uri(uri), uri);
}

}  // namespace
}  // namespace mist::test
