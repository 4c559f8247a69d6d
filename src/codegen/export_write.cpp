// Writing an export: the folder check (other files refused unless --force), each file
// written whole or not at all (io/output.hpp), and the scalar names.
#include <filesystem>
#include <set>

#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {

const char* scalar_name(ExportScalar s) {
  return s == ExportScalar::Double ? "double" : s == ExportScalar::Float ? "float" : "fixed";
}

ExportScalar parse_scalar(const std::string& text, const std::string& option) {
  if (text == "double") return ExportScalar::Double;
  if (text == "float") return ExportScalar::Float;
  if (text == "fixed") return ExportScalar::Fixed;
  throw InputError(option, "'" + text + "' is not a scalar type; allowed: double, float, fixed");
}

const std::vector<std::string>& export_file_names() {
  static const std::vector<std::string> names{"cdc_controller.h", "cdc_controller.c", "cdc_dynamics.c", "README.md"};
  return names;
}

void check_export_folder(const std::string& dir, bool force, const std::string& option) {
  namespace fs = std::filesystem;
  check_output_folder(option, dir);
  const std::vector<std::string>& names = export_file_names();
  const std::set<std::string> ours(names.begin(), names.end());
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !force) {
    std::vector<std::string> others;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (!ours.count(entry.path().filename().string())) others.push_back(entry.path().filename().string());
    if (!others.empty())
      throw InputError(option, dir + " holds other files than an export's (" + others.front() +
                       (others.size() > 1 ? " and " + std::to_string(others.size() - 1) + " more" : std::string()) +
                       "); name a new or an empty folder, or add --force to write beside them");
  }
}

void write_export(const GeneratedExport& e, const std::string& dir, bool force, const std::string& option) {
  namespace fs = std::filesystem;
  check_export_folder(dir, force, option);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(option, "cannot create " + dir + ": " + ec.message());
  for (const auto& f : e.files) write_file_atomic((fs::path(dir) / f.first).string(), f.second);
}

}  // namespace cdcsynth
