#pragma once

// Test helpers: network namespaces that the tests create and always remove,
// and processes run inside them.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tipflow::transport::test {

inline int sh(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Namespaces left by a test run that was killed (its pid is gone): a
// destructor that never ran cannot have removed them.
inline void remove_stale_namespaces() {
  FILE* p = popen("ip netns list 2>/dev/null", "r");
  if (!p) return;
  std::vector<std::string> stale;
  char line[256];
  while (std::fgets(line, sizeof line, p)) {
    const std::string name = std::string(line).substr(0, std::string(line).find_first_of(" \n"));
    if (name.rfind("tfdds_", 0) != 0) continue;
    const pid_t owner = std::atoi(name.c_str() + 6);
    if (owner > 0 && owner != getpid() && kill(owner, 0) != 0 && errno == ESRCH) stale.push_back(name);
  }
  pclose(p);
  for (const auto& n : stale) sh("ip netns del " + n + " 2>/dev/null && rm -rf /dev/shm/" + n + ".shm");
}

// A namespace with only `lo` up, removed in the destructor (also when a test
// fails): a "machine" of its own, its network and its shared memory.
//
// Fast DDS's shared-memory transport and data-sharing keep their ports and
// segments as files in /dev/shm, which network namespaces do not separate:
// without this, the participants of two "machines" (or of two tests) with
// the same participant id listened on the same port file, and the files a
// killed process leaves behind (a SIGKILL test makes them on purpose) stayed
// for every later test to open. Each command run here therefore sees, as its
// /dev/shm, a directory of this namespace's own (bind-mounted in the mount
// namespace `ip netns exec` makes for the command), removed with it.
class Netns {
 public:
  explicit Netns(const std::string& tag)
      : name_("tfdds_" + std::to_string(getpid()) + "_" + tag), shm_("/dev/shm/" + name_ + ".shm") {
    remove_stale_namespaces();
    sh("ip netns del " + name_ + " 2>/dev/null");
    if (sh("ip netns add " + name_) != 0) throw std::runtime_error("cannot create network namespace " + name_);
    sh("ip -n " + name_ + " link set lo up");
    sh("rm -rf " + shm_);
    if (sh("mkdir -m 1777 " + shm_) != 0) throw std::runtime_error("cannot create " + shm_);
  }
  ~Netns() {
    sh("ip netns del " + name_ + " 2>/dev/null");
    sh("rm -rf " + shm_);
  }
  Netns(const Netns&) = delete;
  Netns& operator=(const Netns&) = delete;
  const std::string& name() const { return name_; }
  // Its own /dev/shm where Fast DDS keeps its ports and segments.
  const std::string& shm_dir() const { return shm_; }
  // `cmd` (words and quotes as a shell reads them; a redirection after it
  // applies to the whole) run in this namespace, with its own /dev/shm.
  std::string exec(const std::string& cmd) const {
    return "ip netns exec " + name_ + " sh -c 'mount --bind " + shm_ + " /dev/shm && exec \"$@\"' tfdds " + cmd;
  }

 private:
  std::string name_, shm_;
};

// Waits (polling, bounded) until `pred` holds; false on timeout.
template <class F>
bool eventually(F pred, double timeout_s = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    usleep(20000);
  }
  return pred();
}

// What a command printed (its stdout), trailing newline removed.
inline std::string output_of(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "";
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// The ends of a veth pair, each in its namespace.
struct VethPair {
  std::string a, b;  // interface names, in namespaces a and b
};

// A statistics counter of an interface (e.g. "tx_packets"), read inside its
// namespace (sysfs shows the reader's namespace only under `ip netns exec`).
inline std::uint64_t if_counter(const Netns& ns, const std::string& dev, const std::string& counter) {
  const std::string v = output_of(ns.exec("cat /sys/class/net/" + dev + "/statistics/" + counter));
  if (v.empty()) throw std::runtime_error("cannot read " + counter + " of " + dev + " in " + ns.name());
  return std::stoull(v);
}

// Two namespaces joined by a veth pair: 198.18.0.1/24 and 198.18.0.2/24, no
// IPv6 on either end (no router solicitations, no MLD), both ends up: until
// the kernel reports an end operationally up, Fast DDS does not list its
// address and leaves the interface out.
inline VethPair link_pair(const Netns& a, const Netns& b) {
  const VethPair v{"tfa" + std::to_string(getpid() % 100000), "tfb" + std::to_string(getpid() % 100000)};
  if (sh("ip link add " + v.a + " netns " + a.name() + " type veth peer name " + v.b + " netns " + b.name()) != 0)
    throw std::runtime_error("cannot create the veth pair");
  sh(a.exec("sysctl -q -w net.ipv6.conf." + v.a + ".disable_ipv6=1"));
  sh(b.exec("sysctl -q -w net.ipv6.conf." + v.b + ".disable_ipv6=1"));
  sh("ip -n " + a.name() + " addr add 198.18.0.1/24 dev " + v.a);
  sh("ip -n " + b.name() + " addr add 198.18.0.2/24 dev " + v.b);
  sh("ip -n " + a.name() + " link set " + v.a + " up");
  sh("ip -n " + b.name() + " link set " + v.b + " up");
  const auto up = [](const Netns& ns, const std::string& dev) {
    return eventually([&] { return sh("ip -n " + ns.name() + " -o link show dev " + dev + " | grep -q 'state UP'") == 0; }, 10);
  };
  if (!up(a, v.a) || !up(b, v.b)) throw std::runtime_error("the veth pair did not come up");
  return v;
}

// A shell command run in the background, its output in a log file.
class Background {
 public:
  Background(const std::string& cmd, const std::string& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >" + log + " 2>&1").c_str(), nullptr);
      _exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0 && !reaped_) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void signal(int sig) const { kill(pid_, sig); }
  // Exit code, waiting at most `timeout_s` (then kills it and returns -1).
  int wait(double timeout_s = 120) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (std::chrono::steady_clock::now() > end) {
        stop_after_timeout(timeout_s);
        return -1;
      }
      usleep(20000);
    }
  }
  // What the command printed; after a timeout, what it printed once asked
  // to stop, and what its processes were doing when the wait gave up.
  std::string log() const {
    std::ifstream f(log_);
    std::stringstream s;
    s << f.rdbuf();
    std::string text = s.str();
    if (!timeout_note_.empty()) {
      // The note goes where the log stood at SIGTERM; what it printed after
      // follows, then what was left running.
      const std::size_t at = std::min(term_at_, text.size());
      text = text.substr(0, at) + timeout_note_ + text.substr(at) + after_note_;
    }
    return text;
  }

 private:
  // Each process of the command's group: pid, state (R, S, T: stopped...),
  // kernel wait channel and command line, read from /proc (no ps needed).
  std::string group_snapshot() const {
    std::string out;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string pid = e.path().filename().string();
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream stat(e.path() / "stat");
      std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
      const auto close = text.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream rest(text.substr(close + 2));
      std::string state;
      long ppid = 0, pgrp = 0;
      rest >> state >> ppid >> pgrp;
      if (pgrp != pid_) continue;
      std::ifstream wchan_f(e.path() / "wchan"), cmd_f(e.path() / "cmdline");
      std::string wchan, cmd((std::istreambuf_iterator<char>(cmd_f)), std::istreambuf_iterator<char>());
      std::getline(wchan_f, wchan);
      for (char& c : cmd)
        if (c == '\0') c = ' ';
      out += "  " + pid + " " + state + " " + (wchan.empty() ? "-" : wchan) + "  " + cmd.substr(0, 160) + "\n";
    }
    return out;
  }

  // Says what the group was doing, asks the command (a supervisor, which
  // stops its processes in order) to stop with SIGTERM, keeps what they
  // print for 20 s, then kills whatever is left.
  void stop_after_timeout(double timeout_s) {
    timeout_note_ = "\n[test] no exit after " + std::to_string(static_cast<int>(timeout_s)) +
                    " s; its processes (pid, state, wait channel, command):\n" + group_snapshot() +
                    "[test] SIGTERM sent; what follows came after it, for at most 20 s\n";
    std::error_code ec;
    const auto size = std::filesystem::file_size(log_, ec);
    term_at_ = ec ? 0 : static_cast<std::size_t>(size);
    kill(pid_, SIGTERM);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    int st = 0;
    while (waitpid(pid_, &st, WNOHANG) != pid_) {
      if (std::chrono::steady_clock::now() > end) {
        after_note_ = "[test] still running 20 s after SIGTERM:\n" + group_snapshot() + "[test] SIGKILL sent\n";
        kill(-pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        break;
      }
      usleep(20000);
    }
    kill(-pid_, SIGKILL);  // whatever of the group outlived the command
    reaped_ = true;
  }

  std::string timeout_note_, after_note_;
  std::size_t term_at_ = 0;  // the log's size when SIGTERM was sent
  std::string log_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

inline std::vector<std::string> lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

}  // namespace tipflow::transport::test
