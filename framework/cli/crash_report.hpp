#pragma once

// A fatal signal (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) in the tipflow
// command writes one report to stderr before the process dies of it: which
// command and process, the signal, and the stack of the thread it hit. The
// signal's own default action follows (core dump, exit status 128 + signal),
// so a supervisor or a shell still sees the crash for what it is. A split
// run's processes share one stderr: the report names its process, so a crash
// found only in a CI log can be placed.
#include <string>

namespace tipflow::cli {

// Installs the handlers; `who` heads the report ("tipflow run [src]").
void install_crash_report(const std::string& who);

// For a thread about to end the process normally (return from main, or
// _Exit): if a fatal signal's report is being written on another thread,
// the process must not end as if nothing had happened. It waits for the
// report to end the process, and after two seconds ends it by that signal
// itself. Measured: a process stopping in an orderly way while a SIGSEGV's
// report walked its stack exited 0, its crash unreported to the supervisor.
void end_process_if_crashing();

}  // namespace tipflow::cli
