#pragma once
// T_beta sweeps (`cdcsynth sweep`, `cdcsynth merge`), the work: at each T_beta ("point") the
// four bounds and every k_o condition for each lemma variant, and the simulated metrics of
// the proposed controllers at each payload, computed in forked workers and kept in an
// append-only store that a crash, a resume or a merge of shards reads back. Layout of a
// sweep folder (docs/report.md):
//   manifest.json  what makes two sweeps the same (spec SHA-256, options) and the shard
//   points.jsonl   one JSON record per finished point, appended and flushed at once
//   sweep.csv      one row per point (appended as points finish, sorted when the sweep ends)
//   sweep.json     every record in point order, the largest certified T_beta per result (from
//                  the proven upper bounds) and the largest the sampled bounds would allow
//   sweep_*.svg    bounds, k_o intervals and simulated error against T_beta
// This layer writes manifest.json and points.jsonl and keeps sweep.csv's rows while points
// finish (in the format SweepRun::table gives); sweep.csv whole, sweep.json and the plots
// are drawn from the records by the presentation layer (report/sweep.hpp) once the runner
// returns. A point's record depends on the spec, the options and its T_beta only (fixed
// seed, single-threaded analysis), never on scheduling, so a resumed or sharded-and-merged
// sweep writes the same bytes as an uninterrupted one.
#include <iosfwd>
#include <string>
#include <vector>

#include "cdcsynth/analysis/certify.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/spec.hpp"

namespace cdcsynth {

/// The keys of a sweep record (docs/json.md) that the sweep's checks, table and plots read;
/// a condition's key is its result's (result_infos(), analysis/conditions.hpp).
namespace sweep_keys {
inline const std::vector<const char*> kVariants = lemma_variant_keys();  // lemma_variants(), in order
inline const char* const kBounds[] = {"N", "M", "N_inf", "M_inf"};
inline const char* const kMetrics[] = {"theta_max_deg", "theta_rms_deg", "tau_max_Nm", "tau_rms_Nm", "s_max", "s_max_inf"};
}  // namespace sweep_keys

struct SweepOptions {
  std::vector<double> tbeta;                 // s, the points in order
  std::vector<double> payloads;              // kg, simulated at every point
  std::vector<std::string> controllers = default_controllers(true);  // theorem1, theorem2
  long budget = 0;                           // evaluations per bound
  unsigned seed = 1;
  // Proven upper bounds at every point, as `analyze` (its defaults: 1 %, 40000 boxes per
  // bound); false (--no-certify): sampled lower bounds only, and nothing is called certified.
  // A wall-clock limit (max_seconds) makes a point's record depend on the machine's load.
  bool certify = true;
  CertifyOptions certify_options;
  int shard_index = 1, shard_count = 1;      // --shard K/N: points K-1, K-1+N, ... (0-based)
};

/// "5ms:100ms:5ms" -> 5, 10, ..., 100 ms (the end included when it lies on the grid, to
/// within 1e-9 of a step); also a comma-separated list. Throws InputError naming `option`.
std::vector<double> parse_tbeta_range(const std::string& option, const std::string& text);
/// "2/4" -> {2, 4}; throws InputError unless 1 <= K <= N.
std::pair<int, int> parse_shard(const std::string& text);

/// The points this shard computes (0-based indices into options.tbeta).
std::vector<size_t> shard_points(const SweepOptions& options);

/// The manifest (JSON text): {"sweep": identity, "shard": {...}}. Two sweeps are the same
/// when their identities are equal: tool version, spec SHA-256, T_beta list, payloads,
/// controllers, budget, seed, certification (on or off, tolerance, boxes and seconds per bound).
std::string sweep_manifest(const Spec& spec, const std::string& spec_sha256, const SweepOptions& options);

/// One point's record (a single JSON line, no newline). Deterministic. A diverged
/// simulation is recorded (metrics null, the reason kept), not thrown; a failed analysis
/// throws NumericalError.
std::string compute_sweep_point(const Spec& spec, const SweepOptions& options, size_t index);

/// Reads DIR/points.jsonl: the records of the sweep `manifest` (JSON text) describes, one
/// per point in the order first seen. A last line cut short by a crash (no newline) is
/// dropped and the file truncated to the last complete line; a line that is not JSON, not a
/// whole record, another sweep's (its sweep_id differs), outside the sweep's points or a
/// repeat of a point is skipped, costing that line only. `note` says what was dropped.
std::vector<std::string> recover_points(const std::string& dir, const std::string& manifest,
                                        std::string* note = nullptr);

/// A table of the records that the runner keeps in DIR while points finish, so that a long
/// sweep can be watched and a crash keeps the rows of the points it finished (sweep.csv: its
/// format belongs to the presentation layer, report/sweep.hpp). Written whole from the
/// records already in DIR when a run starts, then one row appended and synced per point.
class SweepRowTable {
 public:
  virtual ~SweepRowTable() = default;
  virtual const char* file_name() const = 0;
  virtual std::string whole(const std::string& manifest, const std::vector<std::string>& records) const = 0;
  virtual std::string row(const std::string& record) const = 0;
};

struct SweepRun {
  int jobs = 1;
  bool resume = false;  // keep the points already in DIR
  bool force = false;   // overwrite a DIR holding another sweep (or this one, without resume)
  const SweepRowTable* table = nullptr;  // kept while points finish; none: points.jsonl only
  std::ostream* progress = nullptr;  // progress line and notes (stderr)
  bool progress_tty = false;         // rewrite one line (\r) instead of a line per point
};

struct SweepOutcome {
  size_t points = 0, computed = 0, resumed = 0;
  double seconds = 0;
  bool complete = false;  // every point of the whole sweep is in DIR (not just this shard's)
  std::string manifest;              // DIR/manifest.json's text
  std::vector<std::string> records;  // every record DIR holds, in point order (= points.jsonl)
};

/// Throws InputError (exit 2) for options no point could run with: no T_beta, a T_beta that is
/// no positive multiple of T_alpha or holds too many samples, no payload, a budget out of
/// range. run_sweep() calls it before it creates any folder.
void check_sweep_options(const Spec& spec, const SweepOptions& options);

/// Runs (or resumes) a sweep into `dir`: manifest.json, points.jsonl in point order at the
/// end, and run.table's file while points finish. With jobs > 1 the points run in forked worker
/// processes, one point per process: Ipopt 3.11 + MUMPS is not thread-safe and the
/// analysis serialises every Ipopt call behind one mutex, so threads would queue on it.
/// Throws InputError (exit 2) when DIR holds another sweep and neither force nor resume
/// applies; NumericalError when a point's analysis fails (finished points are kept).
SweepOutcome run_sweep(const Spec& spec, const std::string& spec_sha256, const SweepOptions& options,
                       const std::string& dir, const SweepRun& run);

/// Merges shard folders into `out` (manifest.json and points.jsonl as an unsharded sweep
/// writes them; the tables are the presentation layer's, as after run_sweep). Throws InputError
/// when they are not shards of one sweep (identity or shard count differ, a shard repeats
/// or is missing, a point is missing).
SweepOutcome merge_sweeps(const std::vector<std::string>& dirs, const std::string& out, std::ostream* progress);

/// Throws InputError (--sweep) unless `dir` holds a finished sweep of the spec whose SHA-256
/// is given: a valid manifest and sweep.json (every key checked), not a single shard, one
/// record for each of its points, the same spec file.
void check_sweep_for_report(const std::string& dir, const std::string& spec_sha256);

}  // namespace cdcsynth
