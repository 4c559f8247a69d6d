// Software in the loop: an export folder's C compiled, loaded and run as a controller.
#include "cdcsynth/sim/exported.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {
namespace {
namespace fs = std::filesystem;

// The C side of the loop: converts the simulation's doubles to the export's scalar and back,
// and keeps the state on the heap (one per controller, so runs on several threads do not
// share it). Written beside the generated code, never into the export folder.
const char* kShim = R"(#include <stdlib.h>
#include "cdc_controller.h"
#ifdef CDC_FRAC /* fixed point: value = x / 2^CDC_FRAC */
#define CDC_SIL_IN(x) ((cdc_real)((x) * (double)(1L << CDC_FRAC) + ((x) >= 0 ? 0.5 : -0.5)))
#define CDC_SIL_OUT(x) ((double)(x) / (double)(1L << CDC_FRAC))
#else
#define CDC_SIL_IN(x) ((cdc_real)(x))
#define CDC_SIL_OUT(x) ((double)(x))
#endif
void *cdc_sil_new(void) { return malloc(sizeof(cdc_state)); }
void cdc_sil_free(void *s) { free(s); }
void cdc_sil_init(void *s) { cdc_init((cdc_state *)s); }
long cdc_sil_tick(void *s) { return ((cdc_state *)s)->tick; }
int cdc_sil_dof(void) { return CDC_N; }
void cdc_sil_step(void *s, const double *q, const double *qd, double *tau) {
  cdc_real a[CDC_N], b[CDC_N], c[CDC_N];
  int i;
  for (i = 0; i < CDC_N; ++i) { a[i] = CDC_SIL_IN(q[i]); b[i] = CDC_SIL_IN(qd[i]); }
  cdc_step((cdc_state *)s, a, b, c);
  for (i = 0; i < CDC_N; ++i) tau[i] = CDC_SIL_OUT(c[i]);
}
)";

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// The compiler command: $CC (words), else cc; InputError when its program is not found.
std::vector<std::string> c_compiler() {
  const char* env = std::getenv("CC");
  std::vector<std::string> cmd = split_words(env && *env ? env : "cc");
  const std::string prog = cmd.front();
  bool found = prog.find('/') != std::string::npos && ::access(prog.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string d; !found && std::getline(dirs, d, ':');)
    found = !d.empty() && ::access((fs::path(d) / prog).c_str(), X_OK) == 0;
  if (!found)
    throw InputError("--controller", "exported: no C compiler: '" + prog + "'" +
                     (env && *env ? " ($CC)" : " (set $CC to name one)") + " is not found on PATH");
  return cmd;
}

// Runs `cmd`, its output into `log`; the exit status (or -1 when it could not start).
int run_command(const std::vector<std::string>& cmd, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const std::string& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  set_running_child(pid);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  set_running_child(0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Exported final : public DiscreteController {
 public:
  Exported(const ExportedInfo& info, int dof, double talpha) : info_(info), name_("exported:" + info.dir) {
    if (info.dof != dof)
      throw InputError("--controller", name_ + " has " + std::to_string(info.dof) + " joints; the spec's robot has " +
                       std::to_string(dof));
    if (std::fabs(info.talpha - talpha) > 1e-12 * talpha)
      throw InputError("--controller", name_ + " runs at T_alpha = " + std::to_string(info.talpha) +
                       " s; the spec's is " + std::to_string(talpha) + " s");
    timing_.feedback_period = info.talpha;  // the C code latches its own T_beta
    load();
    tau_ = VecN::Zero(info.dof);
    reset();
  }
  ~Exported() override {
    if (state_) free_(state_);
    if (handle_) ::dlclose(handle_);
  }
  const ControllerTiming& timing() const override { return timing_; }
  const VecN& feedback(long k, const Measurement& y, const TrajectoryPoint&) override {
    if (tick_(state_) != k)
      throw NumericalError(name_ + ": asked for tick " + std::to_string(k) + ", the C code is at tick " +
                           std::to_string(tick_(state_)));
    step_(state_, y.q.data(), y.qd.data(), tau_.data());
    return tau_;
  }
  void reset() override { init_(state_); }
  const std::string& name() const override { return name_; }

 private:
  template <class F>
  F symbol(const char* s) {
    void* p = ::dlsym(handle_, s);
    if (!p) throw InputError("--controller", name_ + ": the compiled code lacks " + std::string(s));
    return reinterpret_cast<F>(p);
  }

  void load() {
    const std::vector<std::string> cc = c_compiler();
    std::string tmpl = (fs::temp_directory_path() / "cdcsynth-sil-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw InputError("--controller", name_ + ": cannot create a temporary folder");
    const fs::path tmp = tmpl;
    struct Cleanup {
      fs::path p;
      ~Cleanup() {
        std::error_code ec;
        fs::remove_all(p, ec);
      }
    } cleanup{tmp};
    { std::ofstream(tmp / "cdc_sil.c") << kShim; }
    std::vector<std::string> cmd = cc;
    for (const char* a : {"-std=c99", "-O2", "-fPIC", "-shared"}) cmd.push_back(a);
    cmd.insert(cmd.end(), {"-I", info_.dir, "-o", (tmp / "cdc_sil.so").string(), (tmp / "cdc_sil.c").string(),
                           (fs::path(info_.dir) / "cdc_controller.c").string()});
    const fs::path dynamics = fs::path(info_.dir) / "cdc_dynamics.c";  // --feedforward online
    if (fs::exists(dynamics)) cmd.push_back(dynamics.string());
    cmd.push_back("-lm");
    const std::string log = (tmp / "cc.log").string();
    if (run_command(cmd, log) != 0)
      throw InputError("--controller", name_ + ": the C compiler '" + cc.front() + "' failed:\n" + read_text(log));
    handle_ = ::dlopen((tmp / "cdc_sil.so").c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) throw InputError("--controller", name_ + ": dlopen failed: " + std::string(::dlerror()));
    auto dof = symbol<int (*)()>("cdc_sil_dof");
    if (dof() != info_.dof) throw InputError("--controller", name_ + ": the compiled CDC_N differs from the header's");
    free_ = symbol<void (*)(void*)>("cdc_sil_free");
    init_ = symbol<void (*)(void*)>("cdc_sil_init");
    tick_ = symbol<long (*)(void*)>("cdc_sil_tick");
    step_ = symbol<void (*)(void*, const double*, const double*, double*)>("cdc_sil_step");
    state_ = symbol<void* (*)()>("cdc_sil_new")();
    if (!state_) throw NumericalError(name_ + ": out of memory");
  }

  ExportedInfo info_;
  std::string name_;
  ControllerTiming timing_;
  void* handle_ = nullptr;
  void* state_ = nullptr;
  void (*free_)(void*) = nullptr;
  void (*init_)(void*) = nullptr;
  long (*tick_)(void*) = nullptr;
  void (*step_)(void*, const double*, const double*, double*) = nullptr;
  VecN tau_;
};

}  // namespace

ExportedInfo read_exported(const std::string& dir, const std::string& option) {
  const fs::path header = fs::path(dir) / "cdc_controller.h";
  std::ifstream in(header);
  if (!in || !fs::exists(fs::path(dir) / "cdc_controller.c"))
    throw InputError(option, "exported:" + dir + " holds no export (cdc_controller.h and .c); write one with "
                     "cdcsynth export SPEC --out " + dir);
  ExportedInfo info;
  info.dir = dir;
  static const std::regex def(R"(^#define (CDC_\w+) +("?[^ "]*"?))");
  std::map<std::string, std::string> defs;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, def)) defs[m[1]] = m[2];
  }
  const auto get = [&](const std::string& key) {
    const auto it = defs.find(key);
    if (it == defs.end()) throw InputError(header.string(), 0, key, "missing: regenerate with cdcsynth export");
    std::string v = it->second;
    if (v.size() >= 2 && v.front() == '"') v = v.substr(1, v.size() - 2);
    while (!v.empty() && (v.back() == 'L' || v.back() == 'f')) v.pop_back();
    return v;
  };
  info.controller = get("CDC_CONTROLLER");
  info.scalar = get("CDC_SCALAR");
  info.dof = std::stoi(get("CDC_N"));
  info.talpha = std::stod(get("CDC_TALPHA_S"));
  info.tbeta = std::stod(get("CDC_TBETA_S"));
  info.certified = get("CDC_CERTIFIED") == "1";
  return info;
}

std::unique_ptr<DiscreteController> make_exported_controller(const std::string& dir, int dof, double talpha) {
  return std::make_unique<Exported>(read_exported(dir), dof, talpha);
}

}  // namespace cdcsynth
