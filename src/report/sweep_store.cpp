// A sweep folder on disk: the manifest check, crash recovery of points.jsonl, finishing
// (sorted CSV, sweep.json, plots) and merging shards.
#include <algorithm>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "sweep_store.hpp"

namespace cdcsynth {
namespace fs = std::filesystem;
using nlohmann::json;

namespace sweep_files {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

std::optional<json> read_manifest(const std::string& dir) {
  const fs::path path = fs::path(dir) / "manifest.json";
  if (!fs::exists(path)) return std::nullopt;
  try {
    return json::parse(read_text(path));
  } catch (const json::exception&) {
    throw InputError(path.string(), 1, "manifest", "not valid JSON; this folder is not a cdcsynth sweep");
  }
}

std::string differences(const json& a, const json& b) {
  std::string out;
  for (const auto& [key, value] : a.items())
    if (!b.contains(key) || b[key] != value) out += (out.empty() ? "" : ", ") + key;
  for (const auto& [key, value] : b.items())
    if (!a.contains(key)) out += (out.empty() ? "" : ", ") + key;
  return out;
}

void remove_outputs(const std::string& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == "points.jsonl" || name == "sweep.csv" || name == "sweep.json" || name.rfind(".point-", 0) == 0 ||
        (name.rfind("sweep_", 0) == 0 && entry.path().extension() == ".svg"))
      fs::remove(entry.path(), ec);
  }
}

void append_line(int fd, const std::string& line, const std::string& what) {
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd, line.data() + done, line.size() - done);
    if (n < 0) throw InputError("output", "appending to " + what + " failed");
    done += static_cast<size_t>(n);
  }
  ::fdatasync(fd);  // on disk before the next point starts: a crash loses at most the running points
}

int open_append(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("output", "cannot append to " + path.string());
  return fd;
}

}  // namespace sweep_files

namespace {

// Complete records of points.jsonl; `cut` receives the byte length of the complete part.
std::vector<std::string> read_points(const fs::path& path, size_t* complete_bytes, std::string* note) {
  std::vector<std::string> out;
  const std::string text = sweep_files::read_text(path);
  size_t start = 0, good = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    bool valid = end != std::string::npos;
    if (valid) {
      try {
        const json j = json::parse(line);
        valid = j.contains("index") && j.contains("variants") && j.contains("simulation");
      } catch (const json::exception&) {
        valid = false;
      }
    }
    if (!valid) {
      if (note)
        *note = "dropped an incomplete record at byte " + std::to_string(start) + " of " + path.string() +
                " (a run was interrupted while writing it); that point is computed again";
      break;
    }
    out.push_back(line);
    good = end + 1;
    start = end + 1;
  }
  if (complete_bytes) *complete_bytes = good;
  return out;
}

}  // namespace

std::vector<std::string> recover_points(const std::string& dir, std::string* note) {
  const fs::path path = fs::path(dir) / "points.jsonl";
  if (!fs::exists(path)) return {};
  size_t good = 0;
  std::vector<std::string> records = read_points(path, &good, note);
  if (good != fs::file_size(path)) fs::resize_file(path, good);
  return records;
}

void finish_sweep(const std::string& dir, const std::string& manifest, std::vector<std::string> records, bool plots) {
  std::map<size_t, std::string> by_index;  // sorted, one per point
  for (std::string& r : records) by_index.emplace(json::parse(r)["index"].get<size_t>(), std::move(r));
  std::vector<std::string> sorted;
  std::string jsonl;
  for (auto& [index, r] : by_index) jsonl += r + "\n", sorted.push_back(std::move(r));
  // In point order too, so that a finished folder does not depend on which worker ended first.
  write_file_atomic((fs::path(dir) / "points.jsonl").string(), jsonl);
  write_file_atomic((fs::path(dir) / "sweep.csv").string(), sweep_csv(manifest, sorted));
  const std::string summary = sweep_json(manifest, sorted);
  write_file_atomic((fs::path(dir) / "sweep.json").string(), summary);
  if (plots && !sorted.empty()) sweep_plots(dir, summary);
}

SweepOutcome merge_sweeps(const std::vector<std::string>& dirs, const std::string& out, bool plots,
                          std::ostream* progress) {
  if (dirs.empty()) throw InputError("cdcsynth merge", "give the shard folders to merge");
  std::optional<json> identity;
  int count = 0;
  std::map<int, std::string> shard_dir;
  std::map<size_t, std::string> records;
  for (const std::string& dir : dirs) {
    const std::optional<json> m = sweep_files::read_manifest(dir);
    if (!m) throw InputError(dir, "not a sweep folder (no manifest.json); give folders written by cdcsynth sweep --out");
    const int k = (*m)["shard"]["index"], n = (*m)["shard"]["count"];
    if (!identity) {
      identity = (*m)["sweep"], count = n;
    } else if ((*m)["sweep"] != *identity) {
      throw InputError(dir, "belongs to another sweep than " + dirs[0] + " (differs in: " +
                                sweep_files::differences(*identity, (*m)["sweep"]) + "); not merged");
    } else if (n != count) {
      throw InputError(dir, "is shard " + std::to_string(k) + "/" + std::to_string(n) + " but " + dirs[0] +
                                " is one of " + std::to_string(count) + " shards; not merged");
    }
    if (shard_dir.count(k))
      throw InputError(dir, "shard " + std::to_string(k) + "/" + std::to_string(n) + " is also in " + shard_dir[k]);
    shard_dir[k] = dir;
    for (const std::string& r : recover_points_read_only(dir)) records.emplace(json::parse(r)["index"].get<size_t>(), r);
  }
  for (int k = 1; k <= count; ++k)
    if (!shard_dir.count(k))
      throw InputError("cdcsynth merge", "shard " + std::to_string(k) + "/" + std::to_string(count) +
                                             " is missing; give every shard folder");
  const std::vector<double> tbeta = (*identity)["tbeta_s"];
  std::string missing;
  for (size_t i = 0; i < tbeta.size(); ++i)
    if (!records.count(i)) missing += (missing.empty() ? "" : ", ") + format_duration(tbeta[i]);
  if (!missing.empty())
    throw InputError("cdcsynth merge", "points not computed yet: T_beta = " + missing +
                                           " (finish those shards with cdcsynth sweep --resume)");
  fs::create_directories(out);
  if (const auto existing = sweep_files::read_manifest(out); existing && (*existing)["sweep"] != *identity)
    throw InputError(out, "holds another sweep; merge into an empty folder");
  sweep_files::remove_outputs(out);
  json manifest = {{"sweep", *identity}, {"shard", {{"index", 1}, {"count", 1}}}, {"merged_from", dirs}};
  const std::string manifest_text = manifest.dump(2) + "\n";
  write_file_atomic((fs::path(out) / "manifest.json").string(), manifest_text);
  std::string jsonl;
  std::vector<std::string> all;
  for (const auto& [index, r] : records) jsonl += r + "\n", all.push_back(r);
  write_file_atomic((fs::path(out) / "points.jsonl").string(), jsonl);
  finish_sweep(out, manifest_text, all, plots);
  SweepOutcome o;
  o.points = tbeta.size();
  o.resumed = all.size();
  o.complete = true;
  o.summary = sweep_summary(sweep_files::read_text(fs::path(out) / "sweep.json"));
  if (progress) *progress << "merged " << count << " shards, " << all.size() << " points, into " << out << "\n";
  return o;
}

std::vector<std::string> recover_points_read_only(const std::string& dir) {
  const fs::path path = fs::path(dir) / "points.jsonl";
  if (!fs::exists(path)) return {};
  return read_points(path, nullptr, nullptr);
}

}  // namespace cdcsynth
