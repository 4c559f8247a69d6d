#pragma once
// Internals shared by the sweep's files (sweep_store.cpp) and its scheduler (sweep_run.cpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace cdcsynth {

namespace sweep_files {
std::string read_text(const std::filesystem::path& path);
/// DIR/manifest.json parsed; nullopt when absent; InputError when not JSON.
std::optional<nlohmann::json> read_manifest(const std::string& dir);
/// The top-level keys in which two identities differ, comma-separated.
std::string differences(const nlohmann::json& a, const nlohmann::json& b);
/// Removes points.jsonl, sweep.csv, sweep.json, sweep_*.svg and stale worker files.
void remove_outputs(const std::string& dir);
/// Opens for appending (O_APPEND); writes one whole line and syncs it.
int open_append(const std::filesystem::path& path);
void append_line(int fd, const std::string& line, const std::string& what);
}  // namespace sweep_files

/// Like recover_points() but never modifies the folder (merge reads shards only).
std::vector<std::string> recover_points_read_only(const std::string& dir);

}  // namespace cdcsynth
