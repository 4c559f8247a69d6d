#pragma once
// The lowest layer (io), which every other may use: writing a file whole or not at all (a
// temporary file renamed into place), and numbers, vectors, matrices and Markdown rows as text.
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cdcsynth {

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed,
/// then renamed. Throws InputError (field "output") when the folder is not writable.
void write_file_atomic(const std::string& path, const std::string& content);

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
