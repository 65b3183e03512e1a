#include "interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

#include "io/atomic_file.hpp"

namespace ivmesh::cli {

namespace {

volatile sig_atomic_t g_line_open = 0;

void write_stderr(const char* s) {
  for (size_t n = std::strlen(s); n > 0;) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= size_t(w);
  }
}

// Only async-signal-safe calls here: unlink (inside remove_open_temporaries), write and _exit.
extern "C" void on_signal(int sig) {
  const int removed = remove_open_temporaries();
  if (g_line_open) write_stderr("\n");
  write_stderr(sig == SIGINT ? "ivmesh: interrupted (SIGINT)" : "ivmesh: terminated (SIGTERM)");
  write_stderr(removed > 0 ? "; unfinished output removed\n" : "; no output written\n");
  ::_exit(128 + sig);
}

void install(int sig) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);  // one handler at a time: a second signal waits for _exit
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaction(sig, &sa, nullptr);
}

}  // namespace

void set_stderr_line_open(bool open) { g_line_open = open ? 1 : 0; }

void install_interrupt_handlers() {
  struct sigaction old {};
  if (sigaction(SIGINT, nullptr, &old) == 0 && old.sa_handler != SIG_IGN) install(SIGINT);
  install(SIGTERM);
}

}  // namespace ivmesh::cli
