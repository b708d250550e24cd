// vbic run: the whole mission of a scenario file in the simulated world, with its outputs.
#include "commands.hpp"
#include "run_output.hpp"
#include "run_threads.hpp"
#include "vbic/scenario/scenario_file.hpp"
#include "vbic/scenario/mission.hpp"
#include "vbic/io/atomic_file.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>
#include <cerrno>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace vbic::app {
namespace {

struct RunOptions {
  std::string scenario;
  std::string out;
  int dump_every = 0;
  std::string record;
  long long seed = -1;
  bool quiet = false;
  bool figures = true;
  int threads = 0;  // 0: as today
  std::vector<std::string> overrides;
};

// share/vbic beside the running program (<prefix>/bin/vbic -> <prefix>/share/vbic), wherever the
// installed tree was moved or --prefix put it; empty when vbic does not run from an installed tree.
std::filesystem::path installed_data_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  const std::filesystem::path dir = exe.parent_path().parent_path() / VBIC_INSTALL_DATA_RELDIR;
  return std::filesystem::is_directory(dir / "scenarios", ec) ? dir : std::filesystem::path();
}

// The bundled scenarios: under share/vbic beside an installed vbic, else next to the sources (a
// build tree), else where CMake was told to install them.
std::filesystem::path data_dir() {
  if (std::filesystem::path installed = installed_data_dir(); !installed.empty()) return installed;
  for (const char* candidate : {VBIC_SOURCE_DATA_DIR, VBIC_INSTALL_DATA_DIR}) {
    std::error_code ec;
    if (std::filesystem::is_directory(std::filesystem::path(candidate) / "scenarios", ec)) return candidate;
  }
  return VBIC_INSTALL_DATA_DIR;
}

// The figure script: installed beside the data (share/vbic/plot_run.py), or tools/ of the sources.
std::filesystem::path figure_script() {
  std::error_code ec;
  if (std::filesystem::path installed = installed_data_dir(); !installed.empty()) {
    if (std::filesystem::exists(installed / "plot_run.py", ec)) return installed / "plot_run.py";
  }
  const std::filesystem::path source = std::filesystem::path(VBIC_SOURCE_DATA_DIR).parent_path() / "tools" / "plot_run.py";
  if (std::filesystem::exists(source, ec)) return source;
  return std::filesystem::path(VBIC_INSTALL_DATA_DIR) / "plot_run.py";
}

// Runs `argv` (argv[0] looked up in PATH) without a shell, so no character of a path is
// interpreted; returns its exit status, or -1 if it could not be started or did not exit.
int run_program(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A new folder under runs/, named after the scenario and the time; never an existing one.
std::filesystem::path fresh_run_dir(const std::filesystem::path& scenario) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::filesystem::path base = std::filesystem::path("runs") / (scenario.stem().string() + "-" + stamp);
  std::filesystem::path dir = base;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = base.string() + "-" + std::to_string(k);
  return dir;
}

void print_metrics(const scenario::MissionResult& r, const std::filesystem::path& out) {
  const scenario::MissionMetrics& m = r.metrics;
  std::printf("status: %s (%s)\n", r.status.c_str(), r.message.c_str());
  for (const scenario::PhaseReport& p : r.phases) {
    std::printf("  %-9s %-18s %s\n", p.name.c_str(), p.status.c_str(), p.message.c_str());
  }
  std::printf("mapping:     ATE %.2f mm, map median error %.2f mm (%.1f %% within 1 cm), %d points, %d/%d frames lost\n",
              1e3 * m.ate_rmse_m, 1e3 * m.map_median_err_m, 100 * m.map_within_1cm, m.map_points, m.frames_lost, m.frames);
  std::printf("planning:    footpoint RMS error %.2f mm, normal error %.2f deg, %.1f %% ok\n", 1e3 * m.footpoint_rmse_m,
              m.normal_mean_err_deg, 100 * m.ok_fraction);
  std::printf("interaction: force RMS error %.3f N, contact %.1f %%, path RMS error %.2f mm, tank min %.1f J\n",
              m.force_rmse_N, 100 * m.contact_fraction, 1e3 * m.path_rmse_m, m.tank_min_J);
  std::printf("timing:      %.1f s simulated in %.1f s\noutputs:     %s\n", m.sim_s, m.wall_s, out.string().c_str());
}

// Figures through matplotlib (plot_run.py); a missing Python is a note, not a failure.
void write_figures(const std::filesystem::path& run_dir) {
  const std::filesystem::path script = figure_script();
  // Debian's interpreter carries python3-matplotlib; another python3 first in PATH may not.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (!std::filesystem::exists(script) || run_program({python, script.string(), run_dir.string()}) != 0) {
    std::fprintf(stderr, "vbic run: note: figures not written (needs python3 with matplotlib and %s)\n",
                 script.string().c_str());
  }
}

int run(const RunOptions& o) {
  const std::filesystem::path scenario_path =
      o.scenario.empty() ? data_dir() / "scenarios" / "half_cylinder.yaml" : std::filesystem::path(o.scenario);
  // --seed N is --set seed=N, last: the resolved scenario and metrics.json then hold it.
  std::vector<std::string> overrides = o.overrides;
  if (o.seed >= 0) overrides.push_back("seed=" + std::to_string(o.seed));
  const scenario::ScenarioFile scenario = scenario::load_scenario_file(scenario_path, overrides);
  if (o.threads > 0) limit_process_threads(o.threads);
  // A recording is never written over anything: refused before the mission writes a byte.
  if (!o.record.empty()) {
    std::error_code ec;
    const std::filesystem::path record(o.record);
    if (std::filesystem::exists(record, ec) && !(std::filesystem::is_directory(record, ec) && std::filesystem::is_empty(record, ec))) {
      throw std::invalid_argument("--record '" + o.record + "' exists and is not an empty folder; a recording is never written over anything");
    }
  }
  // The mission writes beside --out and its outputs move into place only once it succeeded.
  RunOutput output(o.out.empty() ? fresh_run_dir(scenario_path) : std::filesystem::path(o.out));
  scenario::MissionOptions options;
  options.out_dir = output.staging();
  options.dump_every = o.dump_every;
  options.record_dir = o.record;
  options.threads = o.threads;
  if (!o.quiet) options.progress = [](const std::string& line) { std::fprintf(stderr, "vbic run: %s\n", line.c_str()); };
  scenario::MissionResult result;
  try {
    // The scenario as run, every key after --set: `vbic run <out>/scenario.resolved.yaml` repeats it.
    io::write_file_atomically(options.out_dir / "scenario.resolved.yaml", [&](std::ostream& out) {
      out << "# vbic run: " << std::filesystem::absolute(scenario_path).lexically_normal().string() << " resolved";
      for (const std::string& s : overrides) out << " --set " << s;
      out << "\n" << scenario.resolved_yaml;
    });
    result = scenario::run_mission(scenario, options);
    if (o.figures) write_figures(options.out_dir);
  } catch (...) {
    (void)output.failed("the run stopped with an error");
    throw;
  }
  std::filesystem::path where = output.out();
  if (result.status == "ok") {
    output.succeeded();
  } else {
    where = output.failed("the run failed (" + result.status + ")");
  }
  print_metrics(result, where);
  return result.status == "ok" ? 0 : kExitMissionFailed;
}

}  // namespace

std::function<int()> add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a mission scenario in the simulator: scan, map, plan, approach, slide");
  cmd->add_option("scenario", options->scenario, "Scenario file (YAML, docs/scenario.md); default: the half-cylinder one")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out, "Output folder (default: a new folder under runs/)");
  cmd->add_option("--dump-every", options->dump_every, "Write camera frames as PNG every N scan frames (0: none)")
      ->check(kNonNegative);
  cmd->add_option("--record", options->record,
                  "Record every sensor stream the robot read and every rotor command, with the truth, into this new "
                  "folder in the ASL / EuRoC layout (mav0/cam0, imu0, ...; docs/scenario.md)");
  cmd->add_option("--seed", options->seed, "Override the scenario's seed")->check(kNonNegative);
  cmd->add_option("--set", options->overrides, "Override a scenario key: dotted.key=value (YAML value), repeatable");
  cmd->add_option("--threads", options->threads,
                  "Cap every thread pool of the run at N (OpenCV, llvmpipe, the mapping's workers; 1: one thread); "
                  "the outputs do not depend on it. Default: as many as they use")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--quiet", options->quiet, "No progress lines");
  cmd->add_flag("!--no-figures", options->figures, "Do not write the PNG figures");
  return [options] { return run(*options); };
}

}  // namespace vbic::app
