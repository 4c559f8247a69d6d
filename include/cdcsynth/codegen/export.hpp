#pragma once
// `cdcsynth export`: the proposed controller as a self-contained C99 library (issue 14).
//
// The generated cdc_step() runs every T_alpha: the sampled sliding vector (74)-(75), the
// feedback (32) (Theorem 1) or (53)-(55) (Theorem 2) with the boundary layer Delta, and the
// output (29) tau = tau_ff + D^_d u_c, where tau_ff (30) and D^_d (31) are latched every
// T_beta from a const table computed here by cdcsynth's own dynamics. The desired
// trajectory q_d(t), q'_d(t) is evaluated in the C code too (the closed form of the spec's
// profile), so that the calling contract is cdc_step(state, q, q', tau) alone.
//
// Every arithmetic operation of the generated code is written through a counting emitter
// (c_emitter.hpp), so the operation counts printed here and in the generated README are
// those of the code itself (tests/export_generate_test.cpp recounts them by compiling the
// code with a counting scalar type).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cdcsynth/model/run_inputs.hpp"

namespace cdcsynth {

enum class ExportScalar { Double, Float, Fixed };

/// Arithmetic operations of one piece of generated code (comparisons and sign flips are
/// not counted: they are listed apart in the README).
struct OpCount {
  long mul = 0, add = 0, div = 0, sqrt = 0;  // add counts additions and subtractions
  OpCount& operator+=(const OpCount& o) {
    mul += o.mul, add += o.add, div += o.div, sqrt += o.sqrt;
    return *this;
  }
};

struct ExportOptions {
  std::string controller = "theorem1";  // theorem1 | theorem2; the combined forms with `online` only
  ExportScalar scalar = ExportScalar::Double;
  std::optional<double> tbeta;          // s; unset: the spec's first T_beta
  /// --feedforward online: cdc_latch computes (30)-(31) with the generated dynamics
  /// (cdc_dynamics.c) instead of reading a table; double and float only.
  bool online = false;
  /// check's verdict for these gains; when false the README's first line says the gains
  /// are not certified, and `certification` says why ("check: not certified", ...).
  bool certified = false;
  std::string certification;
  std::vector<std::string> certified_by;  // check's reasons, when certified
};

struct CostLine {
  std::string what;  // the equation and what it computes
  OpCount ops;
};

struct ExportCosts {
  std::vector<CostLine> feedback;  // Table I's part of cdc_step, line by line: (74)-(75), (32)/(53), (29)-(31)
  OpCount desired;     // cdc_step's evaluation of q_d(t_k), q'_d(t_k) (not in Table I)
  OpCount latch;       // cdc_latch(): one T_beta event (table: a row copied, no arithmetic; online: q_d and the model)
  long latch_sin_cos = 0;  // online: libm sin and cos calls per latch
  OpCount rnea, crba;      // online: the generated dynamics' share of the latch
  OpCount feedback_total() const {
    OpCount t;
    for (const CostLine& l : feedback) t += l.ops;
    return t;
  }
};

struct GeneratedExport {
  std::vector<std::pair<std::string, std::string>> files;  // file name in DIR, content
  int dof = 0;
  long table_rows = 0;   // T_beta samples: ceil(duration / T_beta) + 1
  long table_bytes = 0;  // the const table, bytes (rows x values per row x sizeof(scalar))
  long ticks_per_latch = 0;
  double talpha = 0, tbeta = 0;  // s
  /// fixed: the Q format (int32_t, frac_bits fractional bits, values in +-2^(31 - frac_bits))
  /// and the largest magnitude it was chosen to hold, with what that is.
  int frac_bits = 0;
  double q_largest = 0;
  std::string q_largest_what;
  ExportCosts costs;
};

/// Generates the files for `run` (its robot as the controller's model, its gains, T_alpha,
/// trajectory). Throws InputError for a controller or trajectory that cannot be exported
/// (the combined forms, CSV trajectories) and for a T_beta that is not a multiple of T_alpha.
GeneratedExport generate_export(const RunInputs& run, const ExportOptions& options);

/// The spec's model as robot-specialised C (--feedforward online): cdc_rnea(q, q', q'', tau)
/// and cdc_mass_matrix(q, D), straight-line, constants folded, for a file that includes
/// cdc_controller.h (cdc_real, CDC_N). Counts exclude sin and cos (libm), counted apart.
struct GeneratedDynamics {
  std::string c_text;
  OpCount rnea, crba;
  long rnea_sin_cos = 0, crba_sin_cos = 0;
};
GeneratedDynamics generate_dynamics(const RobotDescription& robot, ExportScalar scalar);

/// Writes every generated file into `dir` (created when missing), each atomically. Refuses
/// (InputError, field `option`) a folder holding files other than the export's own unless
/// `force`; nothing is written then.
void write_export(const GeneratedExport& e, const std::string& dir, bool force,
                  const std::string& option = "--out");

/// Before any work: what write_export refuses (InputError naming `option`): a folder that
/// cannot be written, or one holding other files than export_file_names() unless `force`.
void check_export_folder(const std::string& dir, bool force, const std::string& option = "--out");
/// The files an export writes: cdc_controller.h, cdc_controller.c, cdc_dynamics.c (online), README.md.
const std::vector<std::string>& export_file_names();

/// "double" / "float" / "fixed", and back (InputError naming `option` for anything else).
const char* scalar_name(ExportScalar s);
ExportScalar parse_scalar(const std::string& text, const std::string& option = "--scalar");

}  // namespace cdcsynth
