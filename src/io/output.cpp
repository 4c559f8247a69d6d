#include "cdcsynth/io/output.hpp"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

namespace {

namespace fs = std::filesystem;

// Temporary files alive now, for the SIGINT/SIGTERM handler: fixed storage, because a
// signal handler may only touch async-signal-safe things (unlink, kill, _exit). 1024 slots:
// a sweep registers three worker files per running worker (up to 256 workers). A path of
// 1024 bytes or more is not registered (it is still removed by ~TempFile, only not on a signal).
constexpr int kSlots = 1024;
char g_temp[kSlots][1024];
std::atomic<bool> g_claimed[kSlots];  // taken by a TempFile
std::atomic<bool> g_used[kSlots];     // its path is complete: the handler may unlink it
std::atomic<pid_t> g_child{0};

extern "C" void on_signal(int signo) {
  const pid_t child = g_child.load();
  if (child > 0) ::kill(child, SIGKILL);
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_temp[i]);
  ::_exit(128 + signo);
}

std::string why(int err) { return std::strerror(err); }

[[noreturn]] void fail_write(const std::string& path, const std::string& what, int err) {
  throw InputError("output", what + " " + path + " failed: " + why(err));
}

// Writes all of `content` to fd, then syncs it to disk; the errno of the first failure.
int write_all(int fd, const std::string& content) {
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<size_t>(n);
  }
  return 0;
}

}  // namespace

TempFile::TempFile(std::string path) : path_(std::move(path)) {
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (path_.size() < sizeof g_temp[i] && g_claimed[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_temp[i], path_.c_str(), path_.size() + 1);
      g_used[i].store(true);
      slot_ = i;
      break;
    }
  }
}

TempFile::~TempFile() {
  if (!path_.empty()) ::unlink(path_.c_str());
  release();
}

void TempFile::release() {
  if (slot_ >= 0) g_used[slot_].store(false), g_claimed[slot_].store(false);
  slot_ = -1;
}

void TempFile::commit(const std::string& target) {
  if (::rename(path_.c_str(), target.c_str()) != 0) {
    const int err = errno;
    fail_write(target, "moving the finished file into", err);
  }
  path_.clear();
  release();
}

void set_running_child(pid_t pid) { g_child.store(pid); }

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGHUP, &sa, nullptr);
}

std::string temp_path_for(const std::string& target, const std::string& tag) {
  const fs::path t(target);
  return (t.parent_path() / ("." + t.filename().string() + "." + tag + "." + std::to_string(::getpid()))).string();
}

std::string resolve_output(const std::string& path) {
  // Through every symlink (a dangling one too: its target is created), at most 40 deep as
  // the kernel allows; the file it names is replaced, the links stay.
  fs::path p(path);
  for (int depth = 0;; ++depth) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec)) || ec) return p.string();
    if (depth == 40) throw InputError("output", path + ": too many levels of symbolic links");
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) throw InputError("output", path + " is a symlink that cannot be read: " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
}

void check_output_file(const std::string& option, const std::string& path) {
  if (path.empty()) throw InputError(option, "needs a file name");
  const std::string real = resolve_output(path);
  std::error_code ec;
  const fs::file_status st = fs::status(real, ec);
  if (fs::is_directory(st)) throw InputError(option, path + " is a folder; name a file");
  if (fs::exists(st) && !fs::is_regular_file(st)) {  // a FIFO or device: written through, if writable
    if (::access(real.c_str(), W_OK) != 0) throw InputError(option, "cannot write " + path + ": " + why(errno));
    return;
  }
  fs::path dir = fs::path(real).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    throw InputError(option, "cannot write " + path + ": the folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError(option, "cannot write " + path + ": the folder " + dir.string() + " is not writable (" + why(errno) + ")");
}

void check_output_folder(const std::string& option, const std::string& path) {
  if (path.empty()) throw InputError(option, "needs a folder name");
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (fs::exists(p, ec) && !fs::is_directory(p, ec))
    throw InputError(option, path + " exists and is not a folder; name a new or an empty folder");
  // The nearest folder that exists must let us create what is missing.
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  if (p.empty() || !fs::is_directory(p, ec))
    throw InputError(option, "cannot create " + path + ": " + p.string() + " is not a folder");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw InputError(option, "cannot write into " + p.string() + " (" + why(errno) + ")");
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string real = resolve_output(path);
  std::error_code ec;
  const fs::file_status st = fs::status(real, ec);
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st)) {
    // A FIFO or a device (/dev/stdout, /dev/null): written through, never replaced.
    const int fd = ::open(real.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) fail_write(path, "opening", errno);
    const int err = write_all(fd, content);
    if (::close(fd) != 0 && err == 0) fail_write(path, "closing", errno);
    if (err) fail_write(path, "writing", err);
    return;
  }
  if (fs::is_directory(st)) throw InputError("output", "cannot write " + path + ": it is a folder");
  TempFile tmp(temp_path_for(real, "tmp"));
  const int fd = ::open(tmp.path().c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    tmp.forget();  // nothing was created
    throw InputError("output", "cannot write " + path + ": " + why(err) + " (is the folder there and writable?)");
  }
  int err = write_all(fd, content);
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err) fail_write(path, "writing", err);
  tmp.commit(real);
}

bool flush_stdout(std::string* error) {
  // std::cout writes through stdout's buffer (sync_with_stdio): the first failing write
  // sets errno, which flushing both keeps.
  errno = 0;
  std::cout.flush();
  int err = errno;
  if (std::fflush(stdout) != 0 && err == 0) err = errno;
  const bool ok = err == 0 && !std::ferror(stdout) && std::cout.good();
  if (!ok && error) *error = err ? why(err) : "write error";
  return ok;
}

namespace {
// Round-off below 1e-13 of the largest entry prints as 0 (it is not information).
double clean(double x, double scale) { return std::fabs(x) < 1e-13 * scale ? 0.0 : x; }
}  // namespace

std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int digits) {
  const double scale = v.size() ? v.cwiseAbs().maxCoeff() : 0.0;
  std::ostringstream os;
  os.precision(digits);
  os << "[";
  for (int i = 0; i < v.size(); ++i) os << (i ? ", " : "") << clean(v[i], scale);
  os << "]";
  return os.str();
}

std::string format_matrix(const Eigen::Ref<const Eigen::MatrixXd>& m, int digits, const std::string& indent) {
  const double scale = m.size() ? m.cwiseAbs().maxCoeff() : 0.0;
  std::ostringstream os;
  for (int i = 0; i < m.rows(); ++i) {
    os << indent;
    for (int j = 0; j < m.cols(); ++j) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%*.*g", digits + 8, digits, clean(m(i, j), scale));
      os << buf;
    }
    os << "\n";
  }
  return os.str();
}

std::string format_number(double value, int digits) {
  std::ostringstream o;
  o.precision(digits);
  o << value;
  return o.str();
}

void markdown_row(std::ostream& o, const std::vector<std::string>& cells) {
  o << "|";
  for (const std::string& c : cells) o << " " << c << " |";
  o << "\n";
}

void markdown_table_head(std::ostream& o, const std::vector<std::string>& cells) {
  markdown_row(o, cells);
  o << "|";
  for (size_t i = 0; i < cells.size(); ++i) o << "---|";
  o << "\n";
}

}  // namespace cdcsynth
