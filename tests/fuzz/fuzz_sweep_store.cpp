// Fuzzes what a sweep folder holds: manifest.json, points.jsonl and sweep.json, split from
// the input at NUL bytes. Reading them (the checks of sweep_validate.cpp) must give records
// or an InputError; and every record that passes must be safe for the code that then
// reads it unchecked (the CSV row, sweep.json, the summary). Seeds: tests/fuzz/corpus/sweep.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "fuzz_util.hpp"
#include "sweep_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::string part[3];
  size_t start = 0;
  for (int k = 0; k < 3 && start <= in.size(); ++k) {
    const size_t end = k < 2 ? in.find('\0', start) : std::string::npos;
    part[k] = in.substr(start, end == std::string::npos ? std::string::npos : end - start);
    start = end == std::string::npos ? in.size() + 1 : end + 1;
  }
  const std::string dir = cdcsynth::fuzz::scratch() + "/sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cdcsynth::fuzz::write_scratch("sweep/manifest.json", part[0]);
  cdcsynth::fuzz::write_scratch("sweep/points.jsonl", part[1]);
  if (!part[2].empty()) cdcsynth::fuzz::write_scratch("sweep/sweep.json", part[2]);
  try {
    const auto manifest = cdcsynth::sweep_files::read_manifest(dir);
    if (manifest) {
      const std::string text = manifest->dump();
      std::string note;
      const std::vector<std::string> records = cdcsynth::recover_points(dir, text, &note);
      for (const std::string& r : records) (void)cdcsynth::sweep_csv_row(r);
      (void)cdcsynth::sweep_csv(text, records);
      (void)cdcsynth::sweep_summary(cdcsynth::sweep_json(text, records));
      const std::string sha = (*manifest)["sweep"]["spec_sha256"];
      cdcsynth::check_sweep_for_report(dir, sha);
      (void)cdcsynth::sweep_summary(cdcsynth::sweep_files::read_text(fs::path(dir) / "sweep.json"));
    }
  } catch (const cdcsynth::InputError&) {
  }
  return 0;
}
