#pragma once
// The lowest layer (io), which every other may use: writing a file whole or not at all (a
// temporary file renamed into place), and numbers, vectors, matrices and Markdown rows as text.
#include <ostream>
#include <sys/types.h>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cdcsynth {

/// Writes `content` to `path` atomically: a temporary file in the same folder, written,
/// synced, then renamed; on any failure the temporary is removed and InputError (field
/// "output") names the system's reason ("No space left on device"). A symlink is written
/// through (the file it names is replaced, the link stays); a FIFO or device node is
/// written to directly, never replaced by a regular file.
void write_file_atomic(const std::string& path, const std::string& content);

/// Before any work: throws InputError(option) unless `path` can be written (its folder
/// exists and is writable; it is not a folder). A FIFO or device must be writable.
void check_output_file(const std::string& option, const std::string& path);
/// Before any work: throws InputError(option) unless `path` is a folder or can be created
/// (it is not an existing file; the nearest existing parent is a writable folder).
void check_output_folder(const std::string& option, const std::string& path);
/// The file an output path names: through a symlink, else the path itself.
std::string resolve_output(const std::string& path);

/// A temporary file's name beside `target`: ".NAME.TAG.PID".
std::string temp_path_for(const std::string& target, const std::string& tag);

/// A temporary file that is removed when this goes out of scope or the process gets
/// SIGINT/SIGTERM/SIGHUP (install_signal_cleanup), unless commit() renamed it into place.
class TempFile {
 public:
  explicit TempFile(std::string path);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }
  void commit(const std::string& target);  // rename into place; InputError with the reason
  void forget() { path_.clear(); release(); }  // nothing to remove (it was never created)

 private:
  void release();
  std::string path_;
  int slot_ = -1;
};

/// SIGINT, SIGTERM, SIGHUP: kill the running child (set_running_child), remove every live
/// TempFile, exit with status 128 + the signal number.
void install_signal_cleanup();
void set_running_child(pid_t pid);  // 0: none

/// Flushes std::cout and stdout; false (and the reason) when a write to standard output
/// failed at any time (a full disk, a closed descriptor).
bool flush_stdout(std::string* error);

/// "[0.4, -0.1, 0.2]" with `digits` significant digits.
std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int digits = 6);

/// A matrix as indented rows, one per line.
std::string format_matrix(const Eigen::Ref<const Eigen::MatrixXd>& m, int digits = 6,
                          const std::string& indent = "  ");

/// A number with `digits` significant digits, as an ostream prints it (0.1, 1.2e+34).
std::string format_number(double value, int digits = 5);

/// A Markdown table row `| a | b |`, and a header row followed by its `|---|` rule.
void markdown_row(std::ostream& o, const std::vector<std::string>& cells);
void markdown_table_head(std::ostream& o, const std::vector<std::string>& cells);

}  // namespace cdcsynth
