#include "tipflow/transport/supervisor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <thread>

#include "tipflow/transport/config.hpp"

namespace tipflow::transport {
namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  const ChildSpec* spec;
  pid_t pid = -1;
  int restarts = 0;
  int code = 0;
  bool done = false;
  bool ended_run = false;
  bool died = false;  // one of its runs reaped so far died of a signal (see died())
};

// `restart`: how many times this process has been started before (0: the
// first start). A restarted process is told so in its environment
// (kRestartEnv): it then keeps off the shared-memory port its killed
// predecessor left (participant.cpp, fresh_participant_id).
pid_t launch(const ChildSpec& s, int restart) {
  std::vector<char*> argv;
  for (const auto& a : s.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The environment is built before fork: the child of a threaded parent
  // may only make async-signal-safe calls before execve.
  const std::string prefix = std::string(kRestartEnv) + "=";
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, prefix.c_str(), prefix.size()) != 0) env_text.emplace_back(*e);
  if (restart > 0) env_text.push_back(prefix + std::to_string(restart));
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw TransportError("cannot start process '" + s.process.name + "': fork failed: " + std::strerror(errno));
  if (pid == 0) {
    // The parent blocks SIGINT/SIGTERM for its signal thread; the child must not inherit that.
    sigset_t all;
    sigfillset(&all);
    sigprocmask(SIG_UNBLOCK, &all, nullptr);
    execve(argv[0], argv.data(), envp.data());
    std::fprintf(stderr, "tipflow: cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

// One line in one write: the children write to the same stream.
void say(std::ostream& log, const std::string& line) { log << line + "\n" << std::flush; }

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

bool wants_restart(const Child& c) {
  const auto& p = c.spec->process;
  if (c.restarts >= p.max_restarts) return false;
  return p.restart == "always" || (p.restart == "on_failure" && c.code != 0);
}

// SIGTERM, carrying kStopAfterPeerDied once a process has died of a signal.
void terminate(pid_t pid, bool peer_died) {
  sigval v{};
  v.sival_int = peer_died ? kStopAfterPeerDied : 0;
  if (sigqueue(pid, SIGTERM, v) != 0) kill(pid, SIGTERM);
}

// Died of a signal that was not the supervisor's own stop.
bool died(int code) { return code > 128 && code != 128 + SIGTERM; }

void stop_all(std::vector<Child>& children, std::ostream& log, double grace_s, bool peer_died) {
  for (auto& c : children)
    if (!c.done) terminate(c.pid, peer_died);
  const auto deadline = Clock::now() + std::chrono::duration<double>(grace_s);
  bool killed = false;
  while (true) {
    bool alive = false;
    for (auto& c : children) {
      if (c.done) continue;
      int st = 0;
      if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
        c.done = true;
        c.code = exit_code(st);
      } else {
        alive = true;
      }
    }
    if (!alive) return;
    if (!killed && Clock::now() > deadline) {
      for (auto& c : children)
        if (!c.done) {
          say(log, "tipflow: process '" + c.spec->process.name + "' did not stop within " + number(grace_s) +
                       " s; killing it");
          kill(c.pid, SIGKILL);
        }
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

std::vector<ChildOutcome> supervise(const std::vector<ChildSpec>& specs, const std::atomic<bool>& stop, std::ostream& log,
                                    double grace_s, bool lockstep) {
  std::vector<Child> children;
  for (const auto& s : specs) children.push_back(Child{&s});
  for (auto& c : children) c.pid = launch(*c.spec, 0);
  const auto outcomes = [&] {
    std::vector<ChildOutcome> out;
    for (const auto& c : children)
      out.push_back({c.spec->process.name, c.code, c.restarts, c.ended_run, c.died || died(c.code)});
    return out;
  };
  // Poll the children: a short period keeps restarts prompt without a
  // SIGCHLD handler competing with the caller's signal handling.
  // A process of this run died of a signal (SIGKILL included).
  const auto peer_died = [&] {
    return std::any_of(children.begin(), children.end(), [](const Child& c) { return c.died; });
  };
  while (true) {
    if (stop.load()) {
      stop_all(children, log, grace_s, peer_died());
      return outcomes();
    }
    bool any = false;
    for (auto& c : children) {
      if (c.done) continue;
      any = true;
      int st = 0;
      if (waitpid(c.pid, &st, WNOHANG) != c.pid) continue;
      c.code = exit_code(st);
      c.died = c.died || died(c.code);
      const std::string ended = "tipflow: process '" + c.spec->process.name + "' ended with code " + std::to_string(c.code);
      if (!lockstep && wants_restart(c) && !stop.load()) {
        ++c.restarts;
        say(log, ended + "; restarting it (" + std::to_string(c.restarts) + " of " +
                     std::to_string(c.spec->process.max_restarts) + ")");
        c.pid = launch(*c.spec, c.restarts);
        continue;
      }
      c.done = true;
      if (c.code == 0) continue;
      if (!lockstep) {
        say(log, ended);
        continue;
      }
      say(log, ended + "; a deterministic (lock-step) run cannot take a restarted process back: stopping the others");
      c.ended_run = true;
      stop_all(children, log, grace_s, peer_died());
      // A crash while stopping is the peer's own fault, not the stop's:
      // named, so that it is not lost behind the process that ended the run.
      for (const auto& o : children)
        if (!o.ended_run && died(o.code) && o.code != 128 + SIGKILL)  // SIGKILL: stop_all's own, past the grace
          say(log, "tipflow: process '" + o.spec->process.name + "' died of signal " + std::to_string(o.code - 128) +
                       " (" + strsignal(o.code - 128) + ") while the others stopped");
      return outcomes();
    }
    if (!any) return outcomes();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

ShmCleanup remove_dead_segments(const std::string& dir) {
  ShmCleanup c;
  std::error_code ec;
  std::vector<std::filesystem::path> locks;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() == 9 + 16 + 3 && n.rfind("fastrtps_", 0) == 0 && n.compare(25, 3, "_el") == 0 &&
        n.find_first_not_of("0123456789abcdef", 9) == 25)
      locks.push_back(e.path());
  }
  for (const auto& lock : locks) {
    const int fd = open(lock.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ++c.in_use;
      close(fd);
      continue;
    }
    const std::filesystem::path segment = lock.string().substr(0, lock.string().size() - 3);
    std::error_code size_ec;
    const auto size = std::filesystem::file_size(segment, size_ec);
    if (std::filesystem::remove(segment, ec)) ++c.segments, c.bytes += size_ec ? 0 : size;
    std::filesystem::remove(lock, ec);
    close(fd);
  }
  return c;
}

}  // namespace tipflow::transport
