#pragma once
/// @file SlurmTestCluster.h
/// A one-node Slurm cluster on localhost for one test suite: munged, slurmctld and slurmd
/// started as root with a generated config in a temporary folder (their own socket, ports,
/// state, logs), stopped by the pids in their pid files at the end (toolchain.md).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "cli/CliTestSupport.h"

namespace vdbmarch::test {

class SlurmTestCluster {
public:
    /// Why this machine cannot run one (not root, Slurm or munge missing); "" when it can.
    static std::string unavailable() {
        if (::geteuid() != 0) return "the one-node Slurm cluster needs root (munged, slurmd)";
        for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"})
            if (shell(std::string("command -v ") + tool) != 0)
                return std::string(tool) + " not found (Debian packages slurm-wlm, munge)";
        return "";
    }

    /// @brief Starts munged, slurmctld and slurmd; if any step fails, whatever had started
    /// is stopped and the folder removed before the error is thrown.
    SlurmTestCluster() {
        // Short: munge's socket path must fit sockaddr_un.
        std::string pattern = "/tmp/vdbmarch-slurm-XXXXXX";
        if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp " + pattern);
        mDir = pattern;
        try {
            start();
        } catch (...) {
            shutdown();
            throw;
        }
    }

    ~SlurmTestCluster() { shutdown(); }
    SlurmTestCluster(const SlurmTestCluster&) = delete;

private:
    void start() {
        for (const char* d : {"state", "spool", "munge", "key"}) std::filesystem::create_directories(mDir + "/" + d);
        // munged wants its socket's folders searchable by all, and its key private.
        using P = std::filesystem::perms;
        for (const char* d : {"", "/munge"})
            std::filesystem::permissions(mDir + d, P::owner_all | P::group_exec | P::others_exec | P::group_read |
                                                       P::others_read);
        std::filesystem::permissions(mDir + "/key", P::owner_all);
        std::string host;
        shell("hostname -s", &host);
        host = host.substr(0, host.find('\n'));
        const int port = 21000 + (::getpid() % 4000) * 2;
        const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
        const long memMiB = long(::sysconf(_SC_PHYS_PAGES) / 1024 * ::sysconf(_SC_PAGESIZE) / 1024);
        const std::string sock = mDir + "/munge/munge.socket";
        std::ofstream(mDir + "/slurm.conf")
            << "ClusterName=vdbmarchtest\nSlurmctldHost=" << host << "\nAuthType=auth/munge\nAuthInfo=socket=" << sock
            << "\nCredType=cred/munge\nSlurmUser=root\nSlurmdUser=root\nSlurmctldPort=" << port
            << "\nSlurmdPort=" << port + 1 << "\nStateSaveLocation=" << mDir << "/state\nSlurmdSpoolDir=" << mDir
            << "/spool\nSlurmctldPidFile=" << mDir << "/slurmctld.pid\nSlurmdPidFile=" << mDir
            << "/slurmd.pid\nSlurmctldLogFile=" << mDir << "/slurmctld.log\nSlurmdLogFile=" << mDir
            << "/slurmd.log\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
               "SelectTypeParameters=CR_Core\nJobAcctGatherType=jobacct_gather/none\n"
               "AccountingStorageType=accounting_storage/none\nMpiDefault=none\nReturnToService=2\n"
               "SlurmdParameters=config_overrides\nSchedulerType=sched/backfill\nNodeName="
            << host << " CPUs=" << cpus << " RealMemory=" << std::max(256L, memMiB - 1024)
            << " State=UNKNOWN\nPartitionName=test Nodes=" << host << " Default=YES MaxTime=INFINITE State=UP\n";
        mConf = mDir + "/slurm.conf";
        ::setenv("SLURM_CONF", mConf.c_str(), 1);
        std::string log;
        const std::string m = mDir + "/munge";
        const std::string key = mDir + "/key/munge.key";
        if (shell("dd if=/dev/urandom of=" + q(key) + " bs=1024 count=1 status=none && chmod 0400 " + q(key) +
                  " && munged --key-file=" + q(key) + " --socket=" + q(sock) +
                  " --pid-file=" + q(m + "/munged.pid") + " --log-file=" + q(m + "/munged.log") + " --seed-file=" +
                  q(m + "/munged.seed"), &log) != 0)
            throw std::runtime_error("munged: " + log);
        if (shell("slurmctld -f " + q(mConf), &log) != 0) throw std::runtime_error("slurmctld: " + log);
        if (shell("slurmd -f " + q(mConf), &log) != 0) throw std::runtime_error("slurmd: " + log);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        std::string state;
        while (std::chrono::steady_clock::now() < deadline) {
            shell("sinfo -h -o %t", &state);
            if (state.rfind("idle", 0) == 0) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        throw std::runtime_error("the node is not idle after 60 s: sinfo says '" + state + "'; " + logs());
    }

    void shutdown() {
        for (const char* pidFile : {"/slurmd.pid", "/slurmctld.pid", "/munge/munged.pid"}) stop(mDir + pidFile);
        ::unsetenv("SLURM_CONF");
        std::error_code ec;
        std::filesystem::remove_all(mDir, ec);
    }

public:
    SlurmTestCluster& operator=(const SlurmTestCluster&) = delete;

    /// @brief Waits until none of `jobIds` is queued or running; false (with the daemons'
    /// logs in `why`) after `seconds` or when a dependency can never be met.
    bool waitFor(const std::vector<std::string>& jobIds, int seconds, std::string& why) const {
        std::string ids;
        for (const auto& id : jobIds) ids += (ids.empty() ? "" : ",") + id;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
        std::string q;
        while (std::chrono::steady_clock::now() < deadline) {
            shell("squeue -h -j " + ids + " -o '%i %T %r'", &q);
            if (q.find_first_not_of(" \n") == std::string::npos) return true;
            if (q.find("DependencyNeverSatisfied") != std::string::npos) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(250));
        }
        why = "squeue: " + q + "\n" + logs();
        return false;
    }

    std::string logs() const {
        return "slurmctld.log: " + readFile(mDir + "/slurmctld.log").substr(0, 4000) +
               "\nslurmd.log: " + readFile(mDir + "/slurmd.log").substr(0, 4000);
    }

private:
    static void stop(const std::string& pidFile) {
        const std::string text = readFile(pidFile);
        const pid_t pid = pid_t(std::atol(text.c_str()));
        if (pid <= 1) return;
        ::kill(pid, SIGTERM);
        for (int i = 0; i < 100 && ::kill(pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (::kill(pid, 0) == 0) ::kill(pid, SIGKILL);
    }

    std::string mDir, mConf;
};

}  // namespace vdbmarch::test
