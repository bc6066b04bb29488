#include "crash_report.hpp"

#include <execinfo.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace tipflow::cli {
namespace {

// Written by install_crash_report before any handler can run, read only by
// the handler: a fixed buffer, because a handler may not allocate.
char g_who[128] = "tipflow";
// The fatal signal whose report is being written (0: none). Set first thing
// in the handler, so that another thread about to end the process knows
// that it must end it by that signal instead (end_process_if_crashing).
volatile sig_atomic_t g_fatal = 0;

void put(const char* s) {
  for (std::size_t n = std::strlen(s); n > 0;) {
    const ssize_t k = ::write(STDERR_FILENO, s, n);
    if (k <= 0) return;
    s += k;
    n -= static_cast<std::size_t>(k);
  }
}

// Only async-signal-safe calls, bar backtrace(), whose first call may load
// libgcc: install_crash_report calls it once beforehand for that reason.
void on_fatal(int sig) {
  g_fatal = sig;
  char head[256];
  // sigabbrev_np is glibc 2.32+ and safe (a table lookup).
  const char* name = sigabbrev_np(sig);
  head[0] = '\0';
  std::strncat(head, "\n", sizeof head - 1);
  std::strncat(head, g_who, sizeof head - std::strlen(head) - 1);
  std::strncat(head, ": fatal signal SIG", sizeof head - std::strlen(head) - 1);
  std::strncat(head, name ? name : "?", sizeof head - std::strlen(head) - 1);
  std::strncat(head, "; the stack of the thread it hit:\n", sizeof head - std::strlen(head) - 1);
  put(head);
  void* frames[64];
  const int n = backtrace(frames, 64);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  put("(end of the crash report)\n");
  // SA_RESETHAND restored the default action: the signal now ends the
  // process as it would have without this report.
  raise(sig);
}

// Ends the process by the fatal signal another thread is reporting.
[[noreturn]] void die_of(int sig) {
  put("(the stack walk did not finish: the process ends of the signal now)\n");
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sigaction(sig, &sa, nullptr);
  sigset_t one;
  sigemptyset(&one);
  sigaddset(&one, sig);
  pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
  raise(sig);
  std::_Exit(128 + sig);  // not reached: the default action of every signal handled here ends the process
}

}  // namespace

void end_process_if_crashing() {
  if (g_fatal == 0) return;
  // The report's thread is still walking its stack (preempted, or waiting
  // for a lock a stopping thread holds). It ends the process itself when it
  // is done: give it two seconds, then end the process for it.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  die_of(g_fatal);
}

void install_crash_report(const std::string& who) {
  std::strncpy(g_who, who.c_str(), sizeof g_who - 1);
  g_who[sizeof g_who - 1] = '\0';
  void* warm[1];
  backtrace(warm, 1);
  // Its own stack, so that a stack overflow in the main thread is reported too.
  static char alt[64 * 1024];
  stack_t ss{};
  ss.ss_sp = alt;
  ss.ss_size = sizeof alt;
  sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = on_fatal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_ONSTACK | SA_NODEFER;
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(sig, &sa, nullptr);
}

}  // namespace tipflow::cli
