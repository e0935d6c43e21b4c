// A worker cut off from the store by a network partition: it runs in its own network namespace,
// joined to the host by a veth pair, and the host's end of the link is taken down mid-unit.
// Its store calls fail within the connection's TCP limits (PgConnection::connect) instead of
// hanging on the kernel's retransmissions, another worker takes its unit over once the lease
// expires, and the commit it makes when the link comes back is refused: the image is the
// embedded server's, bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "server/store/pg_connection.h"
#include "tests/farm/support/farm.h"
#include "tests/support/process.h"

namespace mist::test {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

/// A network namespace mist-part-<id> and a veth pair vh<id> (here) / vn<id> (in it), on a /30
/// of 10.0.0.0/8 taken from `id` (a pid: 22 bits, one /30 each): .1 here, .2 in the namespace.
/// Everything made is removed on destruction, whatever failed in between.
class NetnsLink {
  public:
    explicit NetnsLink(int id)
        : m_ns("mist-part-" + std::to_string(id)),
          m_host_dev("vh" + std::to_string(id)),
          m_ns_dev("vn" + std::to_string(id)) {
        const std::string net = "10." + std::to_string((id >> 14) & 0xff) + "." +
                                std::to_string((id >> 6) & 0xff) + ".";
        const int base = (id & 63) << 2;
        m_host_address = net + std::to_string(base + 1);
        m_ns_address = net + std::to_string(base + 2);
    }
    ~NetnsLink() {
        // Deleting the namespace destroys vn<id>, and a veth pair goes with either end; the
        // second command is for a pair whose end never made it into the namespace.
        run_command("ip netns del " + m_ns);
        run_command("ip link del " + m_host_dev);
    }
    NetnsLink(const NetnsLink&) = delete;
    NetnsLink& operator=(const NetnsLink&) = delete;

    /// Makes the namespace and the link, both ends up. Returns why it cannot when namespaces
    /// are not permitted here (not root, no CAP_NET_ADMIN, no `ip`): the reason to skip. Throws
    /// when a later step fails.
    std::string create() {
        // Leftovers of a test process that died with this pid before cleaning up.
        run_command("ip netns del " + m_ns);
        run_command("ip link del " + m_host_dev);
        const RunResult add = run_command("ip netns add " + m_ns);
        if (add.exit_code != 0)
            return "cannot make a network namespace (`ip netns add` needs root or "
                   "CAP_NET_ADMIN): " +
                   add.output;
        const std::string in_ns = "ip netns exec " + m_ns + " ";
        for (const std::string& cmd :
             {"ip link add " + m_host_dev + " type veth peer name " + m_ns_dev,
              "ip link set " + m_ns_dev + " netns " + m_ns,
              "ip addr add " + m_host_address + "/30 dev " + m_host_dev,
              "ip link set " + m_host_dev + " up",
              in_ns + "ip addr add " + m_ns_address + "/30 dev " + m_ns_dev,
              in_ns + "ip link set " + m_ns_dev + " up", in_ns + "ip link set lo up"})
            sh(cmd);
        return "";
    }
    /// The host's end up or down: down, nothing crosses (the namespace's end loses its carrier).
    void set_up(bool up) { sh("ip link set " + m_host_dev + (up ? " up" : " down")); }

    const std::string& host_address() const { return m_host_address; }
    const std::string& ns_address() const { return m_ns_address; }
    /// WorkerProcess::set_launcher's prefix that runs a command in the namespace.
    std::vector<std::string> launcher() const { return {"ip", "netns", "exec", m_ns}; }

  private:
    static void sh(const std::string& cmd) {
        const RunResult r = run_command(cmd);
        if (r.exit_code != 0)
            throw std::runtime_error("`" + cmd + "` failed (exit " + std::to_string(r.exit_code) +
                                     "): " + r.output);
    }

    std::string m_ns, m_host_dev, m_ns_dev, m_host_address, m_ns_address;
};

/// Waits until `log()` contains one of `needles`; false after `timeout_s`.
bool wait_for_log(const std::function<std::string()>& log, const std::vector<std::string>& needles,
                  double timeout_s) {
    const auto t0 = Clock::now();
    while (seconds_since(t0) < timeout_s) {
        const std::string text = log();
        for (const std::string& n : needles)
            if (text.find(n) != std::string::npos) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

/// `worker` is rendering a unit of `job`, or has rendered it and not committed it yet: it holds
/// the unit's lease, and its session (from `client_address`) is idle after the last statement a
/// worker sends before rendering (the job's unit counts, for its time limit) or after a
/// heartbeat. Cut earlier, the worker would fail that statement and drop the unit unrendered;
/// cut inside a transaction, the server's session would hold the unit's row lock, which claims
/// skip, until the server itself noticed the client gone: the unit could not be taken over.
bool rendering_between_statements(server::PgConnection& db, int64_t job, const std::string& worker,
                                  const std::string& client_address) {
    const bool leased = db.exec_params(
                              "SELECT 1 FROM mist_units WHERE job_id = $1 AND"
                              " worker = $2 AND state = 'leased'",
                              {job, worker})
                            .rows() > 0;
    const server::PgResult sessions = db.exec_params(
        "SELECT state = 'idle' AND (query LIKE 'SELECT state, COUNT(*)%' OR"
        " query LIKE 'UPDATE mist_units u SET lease_expires%')"
        " FROM pg_stat_activity WHERE client_addr = $1::inet",
        {client_address});
    return leased && sessions.rows() == 1 && sessions.text(0, 0) == "t";
}

// The partition lasts until the cut worker has seen a store call fail and a reconnect fail
// with it: about 10 s of tcp_user_timeout (or 11 s of keepalives, for a statement delivered
// whose answer is lost), then one or two connect attempts of at most 5 s. Its heartbeat thread
// has given up by then (the unit, a fraction of a second, was rendered long before), so its
// next store call, once the link is back, is the commit: refused, since the other worker took
// the unit over, whether or not the job has finished meanwhile.
TEST(FarmPartition, ACutOffWorkersLateCommitIsRefusedAndTheImageIsTheSame) {
    NetnsLink net(getpid());
    if (const std::string why = net.create(); !why.empty()) GTEST_SKIP() << why;
    PgServerOptions pg;
    pg.listen_addresses = {"127.0.0.1", net.host_address()};
    Farm farm("partition", pg);
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    const ImageData reference = embedded_image(slow_job(), farm.dir(), kSlowUnits);

    WorkerProcess& cut = farm.add_worker("cut", {"--lease", "1.5"},
                                         {farm.pg().uri_at(net.host_address()), net.launcher()});
    const int64_t id = job_id(serve.submit(slow_job()));
    // The cut comes while "cut" renders, looked at while it is frozen (SIGSTOP), so that it
    // cannot move on between the look and the cut; 100 ms for the server to finish what was
    // sent before it froze. Its store has one session, which the look counts on.
    server::PgConnection db = server::PgConnection::connect(farm.pg().socket_uri(), 5);
    bool ready = false;
    int tries = 0;
    for (; tries < 50 && !ready; ++tries) {
        wait_worker_on_job(serve, "cut", id);
        cut.freeze();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        ready = rendering_between_statements(db, id, "cut", net.ns_address());
        if (!ready) {
            cut.thaw();
            // Out of step with the unit's cycle, so that the next look falls elsewhere in it.
            std::this_thread::sleep_for(std::chrono::milliseconds(17 * tries % 100));
        }
    }
    ASSERT_TRUE(ready) << "the cut worker was never seen rendering";
    net.set_up(false);
    const auto cut_at = Clock::now();
    cut.thaw();
    farm.add_worker("healthy");

    const PromText taken = serve.metrics_when(
        [](const PromText& p) {
            return p.value("mist_unit_lease_expirations_total").value_or(0) >= 1;
        },
        10);
    ASSERT_GE(taken.value("mist_unit_lease_expirations_total").value_or(0), 1.0)
        << "the healthy worker never took the cut worker's unit over";
    const double taken_s = seconds_since(cut_at);
    // Without TCP limits on the connection the call in flight waits on retransmissions for
    // about 15 minutes: 30 s is three times what the limits allow.
    const auto log = [&] { return cut.log_tail(1 << 20); };
    ASSERT_TRUE(wait_for_log(log, {"connection lost"}, 30))
        << "the cut worker's store call is still blocked; its log:\n"
        << cut.log_tail();
    const double lost_s = seconds_since(cut_at);
    ASSERT_TRUE(wait_for_log(log, {"heartbeat failed", "cannot commit yet"}, 15))
        << "the cut worker never gave up reconnecting; its log:\n"
        << cut.log_tail();
    net.set_up(true);
    const double partition_s = seconds_since(cut_at);
    const auto up_at = Clock::now();

    // A connect attempt begun just before the link came back may still fail (its lost SYN is
    // sent again 1 s, then 3 s later; the attempt's limit is 5 s): 20 s covers two of them and
    // the commit's retry after them.
    const PromText m = serve.metrics_when(
        [](const PromText& p) {
            return p.value("mist_unit_commits_refused_total").value_or(0) >= 1;
        },
        20);
    const double refused_s = seconds_since(up_at);
    EXPECT_GE(m.value("mist_unit_commits_refused_total").value_or(0), 1.0)
        << "the cut worker's log:\n"
        << cut.log_tail();
    EXPECT_GE(m.value("mist_unit_lease_expirations_total").value_or(0), 1.0);
    const json done = serve.wait_finished(id, 60);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["progress"]["units_done"], done["progress"]["units_total"]);
    EXPECT_TRUE(same_pixels(job_image(serve, id, farm.dir()), reference));
    const json cut_row = worker_entry(serve, "cut");
    ASSERT_TRUE(cut_row.is_object()) << serve.get("/v1/workers").describe();
    EXPECT_GE(cut_row.value("commits_refused", 0), 1) << cut_row.dump();
    std::printf(
        "[          ] cut at look %d; partition %.1f s: unit taken over after %.1f s, the cut "
        "worker's connection lost after %.1f s; refusal seen %.1f s after the link came back\n",
        tries, partition_s, taken_s, lost_s, refused_s);
    std::printf(
        "[          ] counters: %g lease expirations, %g commits refused, %g leases found lost\n",
        m.value("mist_unit_lease_expirations_total").value_or(0),
        m.value("mist_unit_commits_refused_total").value_or(0),
        m.value("mist_unit_leases_lost_total").value_or(0));
}

}  // namespace
}  // namespace mist::test
