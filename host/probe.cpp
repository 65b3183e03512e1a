#include "host/probe.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <dirent.h>

namespace ivmesh::host {

namespace {

// Entries of /proc/self/task (one per thread); 0 when it cannot be read.
int thread_count_now() {
  DIR* d = opendir("/proc/self/task");
  if (!d) return 0;
  int n = 0;
  while (const dirent* e = readdir(d))
    if (e->d_name[0] != '.') ++n;
  closedir(d);
  return n;
}

void send(int fd, const std::string& reply) {
  for (size_t off = 0; off < reply.size();) {
    const ssize_t w = write(fd, reply.data() + off, reply.size() - off);
    if (w <= 0) return;
    off += size_t(w);
  }
}

// The reply: "O" when the context opened, else the error's kind as a digit and its message.
[[noreturn]] void child(int fd, const ContextOptions& options) {
  try {
    Context ctx(options);
    send(fd, std::string(1, 'O'));
  } catch (const Error& e) {
    send(fd, char('0' + int(e.kind())) + std::string(e.what()));
  } catch (const std::exception& e) {
    send(fd, char('0' + int(ErrorKind::device)) + std::string("vulkan: ") + e.what());
  }
  _exit(0);  // no atexit handlers, no stdio flush: the parent owns those
}

// Reads the child's reply until EOF or the deadline; false on timeout.
bool read_reply(int fd, int timeout_ms, std::string& out) {
  char buf[512];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, timeout_ms);
    if (r == 0) return false;
    if (r < 0) continue;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return true;
    out.append(buf, size_t(n));
  }
}

}  // namespace

std::optional<ProbeOutcome> probe_in_child(const ContextOptions& options, int timeout_ms) {
  if (thread_count_now() != 1) return std::nullopt;
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]), close(fds[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fds[0]);
    child(fds[1], options);
  }
  close(fds[1]);
  std::string reply;
  const bool done = read_reply(fds[0], timeout_ms, reply);
  close(fds[0]);
  if (!done) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ProbeOutcome out;
  if (!done) {
    out.message = "vulkan: the driver did not answer within " + std::to_string(timeout_ms / 1000) + " s";
  } else if (reply == "O") {
    out.ok = true;
  } else if (reply.size() > 1 && reply[0] >= '0' && reply[0] <= '4') {
    out.kind = ErrorKind(reply[0] - '0');
    out.message = reply.substr(1);
  } else if (WIFSIGNALED(status)) {
    out.message = "vulkan: the driver crashed (signal " + std::to_string(WTERMSIG(status)) + ") opening a device";
  } else {
    out.message = "vulkan: the device probe gave no answer";
  }
  return out;
}

}  // namespace ivmesh::host
