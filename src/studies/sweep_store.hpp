#pragma once
// Internals shared by the sweep's store (sweep_store.cpp, sweep_validate.cpp) and its
// scheduler (sweep_run.cpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace cdcsynth {

namespace sweep_files {
std::string read_text(const std::filesystem::path& path);
/// DIR/manifest.json parsed and checked (check_manifest); nullopt when absent; InputError
/// when not JSON or not a manifest.
std::optional<nlohmann::json> read_manifest(const std::string& dir);
/// Throws InputError(file, key path) unless `manifest` has every key the sweep reads, typed.
void check_manifest(const nlohmann::json& manifest, const std::string& file);
/// Throws InputError(file, key path) unless sweep.json's text parsed as `s` is whole.
void check_sweep_json(const nlohmann::json& s, const std::string& file);
/// A short hash of a sweep's identity ("sweep" of the manifest), written into each record
/// so that a record copied from another sweep is recognised.
std::string identity_hash(const nlohmann::json& identity);
/// Why `record` is not a point of the sweep with this identity (empty: it is one).
std::string record_problem(const nlohmann::json& record, const nlohmann::json& identity, const std::string& hash);
/// The top-level keys in which two identities differ, comma-separated.
std::string differences(const nlohmann::json& a, const nlohmann::json& b);
/// Removes points.jsonl, sweep.csv, sweep.json, sweep_*.svg and stale worker files.
void remove_outputs(const std::string& dir);
/// Opens for appending (O_APPEND); writes one whole line and syncs it.
int open_append(const std::filesystem::path& path);
void append_line(int fd, const std::string& line, const std::string& what);
}  // namespace sweep_files

/// Rewrites DIR/points.jsonl with `records` in point order (one per point) and returns them
/// so ordered: a finished folder does not depend on which worker ended first.
std::vector<std::string> store_in_point_order(const std::string& dir, std::vector<std::string> records);

/// Like recover_points() but never modifies the folder (merge reads shards only).
std::vector<std::string> recover_points_read_only(const std::string& dir, const nlohmann::json& manifest,
                                                  std::string* note = nullptr);

}  // namespace cdcsynth
