// The sweep's scheduler: decides what DIR may hold, then computes the missing points of
// this shard, in this process (--jobs 1) or in forked workers (--jobs N > 1), appending each
// finished record to points.jsonl and sweep.csv at once.
//
// Why processes, not threads: Ipopt 3.11 with MUMPS is not thread-safe, so the analysis
// keeps every Ipopt call behind one global mutex (src/analysis/local_search.cpp). Two
// points on two threads then queue on that mutex; measured on paper3dof (budget 20000 per
// bound, 2 cores) two threads gave 1.37x over one, while separate processes each own an
// Ipopt and scale with the cores. Each worker computes one point and exits.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/control/controllers.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/studies/sweep.hpp"
#include "sweep_store.hpp"

namespace cdcsynth {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// What DIR may hold before this run starts; clears it when the run starts over.
void prepare_folder(const std::string& dir, const std::string& manifest, const SweepRun& run) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw InputError("--out", dir + " exists and is not a folder; name a new or an empty folder");
  const json mine = json::parse(manifest);
  const std::optional<json> theirs = sweep_files::read_manifest(dir);
  const bool has_points = fs::exists(fs::path(dir) / "points.jsonl");
  bool start_over = !run.resume;
  if (theirs) {
    const bool same = (*theirs)["sweep"] == mine["sweep"] && (*theirs)["shard"] == mine["shard"];
    if (!same && !run.force) {
      std::string what = sweep_files::differences((*theirs)["sweep"], mine["sweep"]);
      if ((*theirs)["shard"] != mine["shard"]) what += std::string(what.empty() ? "" : ", ") + "shard";
      throw InputError("--out", dir + " holds another sweep (differs in: " + what +
                                    "); use another --out folder, or --force to replace it");
    }
    if (!same) start_over = true;
    if (same && !run.resume && has_points && !run.force)
      throw InputError("--out", dir + " already holds points of this sweep; --resume finishes it, --force starts over");
  } else if (has_points && !run.force) {
    throw InputError("--out", dir + " has points.jsonl but no manifest.json; use another --out or --force");
  }
  fs::create_directories(dir);  // only now: a refused sweep leaves no folder behind
  if (start_over) sweep_files::remove_outputs(dir);
  // Worker files of an interrupted run are never trusted: their points run again.
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().rfind(".point-", 0) == 0) fs::remove(entry.path());
  write_file_atomic((fs::path(dir) / "manifest.json").string(), manifest);
}

class Progress {
 public:
  Progress(std::ostream* out, size_t total, size_t resumed, bool tty)
      : out_(out), total_(total), resumed_(resumed), tty_(tty), start_(std::chrono::steady_clock::now()) {}
  void point_done(size_t computed, double tbeta) {
    if (!out_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = computed / std::max(elapsed, 1e-9);
    const size_t done = resumed_ + computed;
    char line[200];
    std::snprintf(line, sizeof line, "sweep: %zu/%zu points (%zu resumed), %.2f points/s, ETA %.0f s, last T_beta = %s",
                  done, total_, resumed_, rate, (total_ - done) / std::max(rate, 1e-9), format_duration(tbeta).c_str());
    *out_ << (tty_ ? "\r" : "") << line << (tty_ ? "   " : "\n") << std::flush;
  }
  void end() {
    if (out_ && tty_) *out_ << "\n";
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::ostream* out_;
  size_t total_, resumed_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

struct Sink {  // the append-only files: points.jsonl and the run's table (sweep.csv)
  int jsonl = -1, table = -1;
  const SweepRowTable* format = nullptr;
  std::string sweep_id;  // identity_hash() of the manifest, stamped on each record
  void add(const std::string& computed) {
    json r = json::parse(computed);
    r["sweep_id"] = sweep_id;
    const std::string record = r.dump();
    sweep_files::append_line(jsonl, record + "\n", "points.jsonl");
    if (format) sweep_files::append_line(table, format->row(record), format->file_name());
  }
  ~Sink() {
    if (jsonl >= 0) ::close(jsonl);
    if (table >= 0) ::close(table);
  }
};

fs::path worker_file(const std::string& dir, size_t index, const char* ext) {
  return fs::path(dir) / (".point-" + std::to_string(index) + ext);
}

// In the child: compute, write the record (or the error) to a file, exit without running
// the parent's atexit handlers or flushing its buffers.
[[noreturn]] void worker(const Spec& spec, const SweepOptions& o, size_t index, const std::string& dir) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed sweep takes its workers with it
  int code = 0;
  std::string text;
  try {
    text = compute_sweep_point(spec, o, index);
  } catch (const InputError& e) {
    code = 2, text = e.what();
  } catch (const std::exception& e) {
    code = 3, text = e.what();
  }
  const fs::path out = worker_file(dir, index, code ? ".err" : ".json");
  {
    std::ofstream f(worker_file(dir, index, ".tmp"), std::ios::binary);
    f << text;
  }
  std::error_code ec;
  fs::rename(worker_file(dir, index, ".tmp"), out, ec);
  std::_Exit(code);
}

// The parent's claim on a running worker's files (.tmp, .json, .err): removed when the point
// is taken in or fails, and by the signal handler when the sweep is interrupted, so that an
// interrupted sweep leaves no worker file behind (io/output.hpp: TempFile).
struct WorkerFiles {
  TempFile tmp, ok, err;
  WorkerFiles(const std::string& dir, size_t index)
      : tmp(worker_file(dir, index, ".tmp").string()),
        ok(worker_file(dir, index, ".json").string()),
        err(worker_file(dir, index, ".err").string()) {}
};

void run_in_processes(const Spec& spec, const SweepOptions& o, const std::string& dir, const std::vector<size_t>& todo,
                      int jobs, Sink& sink, Progress& progress) {
  std::map<pid_t, size_t> running;
  std::map<size_t, std::unique_ptr<WorkerFiles>> files;  // by point index
  size_t next = 0, computed = 0;
  std::string failure;
  int failure_code = 0;
  while (next < todo.size() || !running.empty()) {
    while (failure.empty() && next < todo.size() && static_cast<int>(running.size()) < jobs) {
      std::cout.flush(), std::cerr.flush();
      files[todo[next]] = std::make_unique<WorkerFiles>(dir, todo[next]);
      const pid_t pid = ::fork();
      if (pid < 0) throw NumericalError("fork failed: cannot start a sweep worker");
      if (pid == 0) worker(spec, o, todo[next], dir);
      running[pid] = todo[next++];
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) continue;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t index = it->second;
    running.erase(it);
    const fs::path ok = worker_file(dir, index, ".json"), bad = worker_file(dir, index, ".err");
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(ok)) {
      sink.add(sweep_files::read_text(ok));
      fs::remove(ok);
      progress.point_done(++computed, o.tbeta[index]);
    } else if (failure.empty()) {
      failure = "T_beta = " + format_duration(o.tbeta[index]) + ": " +
                (fs::exists(bad) ? sweep_files::read_text(bad) : "worker ended abnormally (status " + std::to_string(status) + ")");
      failure_code = WIFEXITED(status) ? WEXITSTATUS(status) : 3;
    }
    files.erase(index);  // removes whatever of its files is left
  }
  if (!failure.empty()) {
    progress.end();
    if (failure_code == 2) throw InputError("sweep", failure);
    throw NumericalError("sweep point failed, finished points kept (--resume continues): " + failure);
  }
}

}  // namespace

void check_sweep_options(const Spec& spec, const SweepOptions& o) {
  if (o.tbeta.empty()) throw InputError("--tbeta", "no points to sweep");
  if (o.tbeta.size() > static_cast<size_t>(limits::kMaxSweepPoints))
    throw InputError("--tbeta", "more than " + std::to_string(limits::kMaxSweepPoints) + " points");
  for (double tb : o.tbeta) {
    tick_period(tb, spec.sampling.talpha, "--tbeta");  // a positive multiple of T_alpha, a count in range
    checked_count(spec.trajectory.type == "csv" ? 0.0 : spec.trajectory.duration / tb + 1,
                  limits::kMaxFeedforwardSamples, "--tbeta", "the number of held feedforward samples at " + format_duration(tb));
  }
  if (o.payloads.empty()) throw InputError("--payload", "give at least one payload (kg)");
  for (double m : o.payloads)
    if (!(m >= 0 && std::isfinite(m))) throw InputError("--payload", "payloads must be finite and >= 0 kg");
  if (o.controllers.empty()) throw InputError("--controller", "give at least one proposed controller");
  check_range(o.budget, 100, limits::kMaxBudget, "--budget");
  if (!(o.certify_options.tol > 0 && o.certify_options.tol < 1))
    throw InputError("--tol", "must be in (0, 1), e.g. 0.01 for 1 %");
  if (o.certify_options.max_boxes < 1) throw InputError("--certify-budget", "must be at least 1 box");
  if (!(o.certify_options.max_seconds > 0)) throw InputError("--certify-seconds", "must be > 0 s");
  if (o.shard_count < 1 || o.shard_index < 1 || o.shard_index > o.shard_count)
    throw InputError("--shard", "needs 1 <= K <= N");
}

SweepOutcome run_sweep(const Spec& spec, const std::string& spec_sha256, const SweepOptions& o, const std::string& dir,
                       const SweepRun& run) {
  check_sweep_options(spec, o);
  const std::string manifest = sweep_manifest(spec, spec_sha256, o);
  prepare_folder(dir, manifest, run);
  std::string note;
  std::vector<std::string> records = run.resume ? recover_points(dir, manifest, &note) : std::vector<std::string>{};
  if (!note.empty() && run.progress) *run.progress << "note: " << note << "\n";
  std::set<size_t> done;
  for (const std::string& r : records) done.insert(json::parse(r)["index"].get<size_t>());
  // The table restarts from the recovered records, so a row cut short by a crash is gone.
  if (run.table) write_file_atomic((fs::path(dir) / run.table->file_name()).string(), run.table->whole(manifest, records));

  const std::vector<size_t> mine = shard_points(o);
  std::vector<size_t> todo;
  for (size_t i : mine)
    if (!done.count(i)) todo.push_back(i);
  SweepOutcome out;
  out.points = mine.size();
  out.resumed = mine.size() - todo.size();
  Progress progress(run.progress, mine.size(), out.resumed, run.progress_tty);
  {
    Sink sink;
    sink.sweep_id = sweep_files::identity_hash(json::parse(manifest)["sweep"]);
    sink.jsonl = sweep_files::open_append(fs::path(dir) / "points.jsonl");
    if (run.table) {
      sink.format = run.table;
      sink.table = sweep_files::open_append(fs::path(dir) / run.table->file_name());
    }
    if (run.jobs <= 1) {
      for (size_t k = 0; k < todo.size(); ++k) {
        sink.add(compute_sweep_point(spec, o, todo[k]));
        progress.point_done(k + 1, o.tbeta[todo[k]]);
      }
    } else {
      run_in_processes(spec, o, dir, todo, run.jobs, sink, progress);
    }
  }
  progress.end();
  out.computed = todo.size();
  out.seconds = progress.seconds();
  out.records = store_in_point_order(dir, recover_points(dir, manifest));
  out.manifest = manifest;
  out.complete = o.shard_count == 1 && out.records.size() >= o.tbeta.size();
  return out;
}

}  // namespace cdcsynth
