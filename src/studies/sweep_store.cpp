// A sweep folder on disk: the manifest check, crash recovery of points.jsonl, the records
// in point order at the end and merging shards.
#include <algorithm>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/studies/sweep.hpp"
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
  json m;
  try {
    m = json::parse(read_text(path));
  } catch (const json::exception&) {
    throw InputError(path.string(), 1, "manifest", "not valid JSON; this folder is not a cdcsynth sweep");
  }
  check_manifest(m, path.string());
  return m;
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

// The records of points.jsonl that belong to the sweep `manifest` describes;
// `complete_bytes` receives the length up to the last newline.
std::vector<std::string> read_points(const fs::path& path, const json& manifest, size_t* complete_bytes,
                                     std::string* note) {
  const json& identity = manifest.at("sweep");
  const std::string hash = sweep_files::identity_hash(identity);
  std::vector<std::string> out;
  std::set<size_t> seen;
  std::string notes;
  auto drop = [&](size_t at, const std::string& what) {
    notes += (notes.empty() ? "" : "; ") +
             ("dropped " + what + " at byte " + std::to_string(at) + " of " + path.string());
  };
  const std::string text = sweep_files::read_text(path);
  size_t start = 0, good = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      drop(start, "an incomplete record (a run was interrupted while writing it; that point is computed again)");
      break;
    }
    const std::string line = text.substr(start, end - start);
    json j;
    std::string why;
    try {
      j = json::parse(line);
      why = sweep_files::record_problem(j, identity, hash);
    } catch (const json::exception&) {
      why = "not JSON";
    }
    if (why.empty() && !seen.insert(j["index"].get<size_t>()).second) why = "a second record of the same point";
    if (why.empty())
      out.push_back(line);
    else
      drop(start, "a line that is no record of this sweep (" + why + ")");
    good = end + 1;
    start = end + 1;
  }
  if (complete_bytes) *complete_bytes = good;
  if (note) *note = notes;
  return out;
}

}  // namespace

std::vector<std::string> recover_points(const std::string& dir, const std::string& manifest, std::string* note) {
  const fs::path path = fs::path(dir) / "points.jsonl";
  if (!fs::exists(path)) return {};
  size_t good = 0;
  std::vector<std::string> records = read_points(path, json::parse(manifest), &good, note);
  if (good != fs::file_size(path)) fs::resize_file(path, good);
  return records;
}

std::vector<std::string> store_in_point_order(const std::string& dir, std::vector<std::string> records) {
  std::map<size_t, std::string> by_index;  // sorted, one per point
  for (std::string& r : records) by_index.emplace(json::parse(r)["index"].get<size_t>(), std::move(r));
  std::vector<std::string> sorted;
  std::string jsonl;
  for (auto& [index, r] : by_index) jsonl += r + "\n", sorted.push_back(std::move(r));
  write_file_atomic((fs::path(dir) / "points.jsonl").string(), jsonl);
  return sorted;
}

SweepOutcome merge_sweeps(const std::vector<std::string>& dirs, const std::string& out, std::ostream* progress) {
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
    std::string note;
    for (const std::string& r : recover_points_read_only(dir, *m, &note)) {
      const size_t index = json::parse(r)["index"].get<size_t>();
      // A shard holds only its own points: K-1, K-1+N, ...
      if (index % static_cast<size_t>(count) != static_cast<size_t>(k - 1)) {
        note += std::string(note.empty() ? "" : "; ") + "dropped point " + std::to_string(index) +
                ", which is not one of shard " + std::to_string(k) + "/" + std::to_string(n) + "'s";
        continue;
      }
      records.emplace(index, r);
    }
    if (!note.empty() && progress) *progress << "note: " << dir << ": " << note << "\n";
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
  // Checked before anything is created: a refused merge leaves no folder behind.
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw InputError("--out", out + " exists and is not a folder");
    const auto existing = sweep_files::read_manifest(out);
    if (existing && (*existing)["sweep"] != *identity)
      throw InputError("--out", out + " holds another sweep; merge into an empty folder");
    if (!existing && !fs::is_empty(out))
      throw InputError("--out", out + " is not empty and holds no sweep; merge into an empty or new folder");
  }
  fs::create_directories(out);
  sweep_files::remove_outputs(out);
  json manifest = {{"sweep", *identity}, {"shard", {{"index", 1}, {"count", 1}}}, {"merged_from", dirs}};
  const std::string manifest_text = manifest.dump(2) + "\n";
  write_file_atomic((fs::path(out) / "manifest.json").string(), manifest_text);
  std::vector<std::string> all;
  for (const auto& [index, r] : records) all.push_back(r);
  SweepOutcome o;
  o.records = store_in_point_order(out, all);
  o.manifest = manifest_text;
  o.points = tbeta.size();
  o.resumed = all.size();
  o.complete = true;
  if (progress) *progress << "merged " << count << " shards, " << all.size() << " points, into " << out << "\n";
  return o;
}

void check_sweep_for_report(const std::string& dir, const std::string& spec_sha256) {
  const std::optional<json> m = sweep_files::read_manifest(dir);
  if (!m) throw InputError("--sweep", dir + " is not a sweep folder (no manifest.json); run cdcsynth sweep --out " + dir);
  const json& id = (*m)["sweep"];
  if (id["spec_sha256"] != spec_sha256)
    throw InputError("--sweep", dir + " is a sweep of another spec (" + id["spec_name"].get<std::string>() +
                                    ", SHA-256 " + id["spec_sha256"].get<std::string>().substr(0, 12) +
                                    "...); sweep this spec first");
  if ((*m)["shard"]["count"] != 1)
    throw InputError("--sweep", dir + " holds one shard of a sweep; cdcsynth merge the shards first");
  const fs::path path = fs::path(dir) / "sweep.json";
  if (!fs::exists(path))
    throw InputError("--sweep", dir + " is not finished (no sweep.json); cdcsynth sweep --resume --out " + dir);
  json s;
  try {
    s = json::parse(sweep_files::read_text(path));
  } catch (const json::exception&) {
    throw InputError(path.string(), 0, "", "not valid JSON; cdcsynth sweep --resume --out " + dir + " rewrites it");
  }
  sweep_files::check_sweep_json(s, path.string());
  if (s["sweep"] != id) throw InputError(path.string(), 0, "sweep", "differs from manifest.json's; the folder was mixed");
  std::set<size_t> seen;
  for (const json& p : s["points"]) seen.insert(p["index"].get<size_t>());
  if (seen.size() != s["points"].size() || seen.size() != id["tbeta_s"].size())
    throw InputError("--sweep", dir + " is incomplete: " + std::to_string(seen.size()) + " of " +
                                    std::to_string(id["tbeta_s"].size()) + " points; cdcsynth sweep --resume --out " + dir);
}

std::vector<std::string> recover_points_read_only(const std::string& dir, const json& manifest, std::string* note) {
  const fs::path path = fs::path(dir) / "points.jsonl";
  if (!fs::exists(path)) return {};
  return read_points(path, manifest, nullptr, note);
}

}  // namespace cdcsynth
