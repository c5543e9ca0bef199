// An X display for VTK's rendering on machines without a screen: Debian's VTK renders only
// through X, so without $DISPLAY we run a private Xvfb for the life of a HeadlessDisplay.
#include <X11/Xlib.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fdem/postprocess/pictures.hpp"

namespace fdem::postprocess {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStartTimeout = std::chrono::seconds(5);
constexpr auto kStopGrace = std::chrono::seconds(2);

std::string findInPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= dirs.size()) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = end > begin ? dirs.substr(begin, end - begin) : ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    begin = end + 1;
  }
  return {};
}

// Closes a file descriptor on scope exit, so every early return of the start is leak-free.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// The last non-empty line Xvfb wrote to stderr: usually says why it did not start.
std::string lastLine(int fd) {
  std::string text;
  char buffer[4096];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, offset);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    offset += n;
    if (text.size() > 65536) text.erase(0, text.size() - 65536);
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const std::size_t nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

// Waits up to `grace` for the child to exit; true when it was reaped.
bool reapWithin(pid_t pid, Clock::duration grace, int* status) {
  const auto deadline = Clock::now() + grace;
  for (;;) {
    const pid_t r = ::waitpid(pid, status, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::shared_ptr<void> openConnection() {
  const char* name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0') return {};
  Display* display = XOpenDisplay(name);
  if (display == nullptr) return {};
  return std::shared_ptr<void>(display, [](void* d) { XCloseDisplay(static_cast<Display*>(d)); });
}

}  // namespace

bool xDisplayAnswers() {
  const char* name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0') return false;
  Display* display = XOpenDisplay(name);
  if (display == nullptr) return false;
  XCloseDisplay(display);
  return true;
}

std::string drawHeadless(const std::function<void()>& draw, const std::string& what) {
  const HeadlessDisplay display;
  if (!display.available()) return what + " were not rendered: " + display.reason() + ".";
  try {
    draw();
  } catch (const std::exception& e) {
    return what + " were not rendered: " + e.what() + ".";
  }
  return {};
}

HeadlessDisplay::HeadlessDisplay() {
  connection_ = openConnection();
  if (connection_) {
    available_ = true;
    display_ = std::getenv("DISPLAY");
    return;
  }
  try {
    startXvfb();
  } catch (const std::exception& e) {  // std::string or vector growth only; never let it out
    stopXvfb();
    available_ = false;
    reason_ = std::string("could not start Xvfb: ") + e.what();
  }
}

HeadlessDisplay::~HeadlessDisplay() {
  stopXvfb();
}

void HeadlessDisplay::startXvfb() {
  const std::string xvfb = findInPath("Xvfb");
  if (xvfb.empty()) {
    reason_ = "Xvfb is not installed (apt-get install xvfb)";
    return;
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    reason_ = std::string("could not start Xvfb: pipe: ") + std::strerror(errno);
    return;
  }
  Fd read_end(fds[0]);
  Fd write_end(fds[1]);
  // Xvfb's stderr goes to an unlinked temporary file: read only when the start fails, and a
  // chatty server can never block on a full pipe nobody reads.
  char log_name[] = "/tmp/fdem-xvfb-XXXXXX";
  Fd log(::mkostemp(log_name, O_CLOEXEC));
  if (log.get() >= 0) ::unlink(log_name);

  const std::string fd_text = std::to_string(write_end.get());
  // -noreset: by default an X server resets when its last client leaves, and refuses
  // connections meanwhile; between two VTK windows that made the second fail ("bad X server
  // connection") now and then. (connection_ guards a server that is not ours.)
  std::vector<std::string> args = {xvfb,           "-displayfd", fd_text, "-screen", "0",
                                   "1920x1080x24", "-nolisten",  "tcp",   "-noreset"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    reason_ = std::string("could not start Xvfb: fork: ") + std::strerror(errno);
    return;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::fcntl(write_end.get(), F_SETFD, 0);  // the one descriptor Xvfb inherits
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) {
      ::dup2(null, STDIN_FILENO);
      ::dup2(null, STDOUT_FILENO);
    }
    if (log.get() >= 0) ::dup2(log.get(), STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  server_pid_ = pid;
  write_end.reset();  // so a dying Xvfb gives us EOF, not a wait until the timeout

  // Xvfb writes the display number and a newline once it accepts connections.
  std::string number;
  const auto deadline = Clock::now() + kStartTimeout;
  bool eof = false;
  while (number.find('\n') == std::string::npos) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    pollfd p{read_end.get(), POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) break;
    char buffer[64];
    const ssize_t n = ::read(read_end.get(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      eof = true;
      break;
    }
    number.append(buffer, static_cast<std::size_t>(n));
  }
  if (number.find('\n') == std::string::npos) {
    int status = 0;
    std::string why;
    if (eof && reapWithin(pid, std::chrono::seconds(1), &status)) {
      server_pid_ = -1;
      why = WIFEXITED(status) ? "Xvfb exited with status " + std::to_string(WEXITSTATUS(status))
                              : "Xvfb was killed by signal " + std::to_string(WTERMSIG(status));
    } else {
      why = "Xvfb did not report a display within " +
            std::to_string(std::chrono::seconds(kStartTimeout).count()) + " s";
    }
    const std::string detail = log.get() >= 0 ? lastLine(log.get()) : std::string();
    stopXvfb();
    reason_ = why + (detail.empty() ? "" : ": " + detail);
    return;
  }
  number.erase(number.find('\n'));

  const char* old = std::getenv("DISPLAY");
  if (old != nullptr) previous_display_ = old;
  display_ = ":" + number;
  ::setenv("DISPLAY", display_.c_str(), 1);
  display_changed_ = true;
  connection_ = openConnection();
  if (!connection_) {
    stopXvfb();
    reason_ = "Xvfb started on display " + display_ + " but does not answer";
    display_.clear();
    return;
  }
  available_ = true;
}

void HeadlessDisplay::stopXvfb() noexcept {
  connection_.reset();  // before the server goes: Xlib ends the process on a lost connection
  if (server_pid_ > 0) {
    int status = 0;
    ::kill(server_pid_, SIGTERM);
    if (!reapWithin(server_pid_, kStopGrace, &status)) {
      ::kill(server_pid_, SIGKILL);
      ::waitpid(server_pid_, &status, 0);
    }
    server_pid_ = -1;
  }
  if (display_changed_) {
    if (previous_display_) {
      ::setenv("DISPLAY", previous_display_->c_str(), 1);
    } else {
      ::unsetenv("DISPLAY");
    }
    display_changed_ = false;
  }
  available_ = false;
}

}  // namespace fdem::postprocess
