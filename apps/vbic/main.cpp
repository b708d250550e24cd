// vbic: vision-based impedance control — command-line front end.
#include "commands.hpp"
#include "map_command.hpp"

#include "vbic/version.hpp"

#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <system_error>

int main(int argc, char** argv) {
  CLI::App app{"vbic: vision-based impedance control for a fully-actuated aerial robot"};
  app.set_version_flag("--version", std::string("vbic ") + vbic::kVersion, "Print vbic's version and exit");
  app.require_subcommand(1);
  const auto project = vbic::app::add_project_command(app);
  const auto render = vbic::app::add_render_command(app);
  const auto run = vbic::app::add_run_command(app);
  const auto map = vbic::app::add_map_command(app);
  const auto replay = vbic::app::add_replay_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : vbic::app::kExitBadInput;
  }
  // Bad input (a file, an option, a scenario key: invalid_argument, or runtime_error naming the
  // file) exits 2; what the input cannot cause exits 3: an I/O error writing the outputs
  // (system_error: a full disk, a folder that cannot be made), memory, a broken invariant.
  try {
    if (app.got_subcommand("project")) return project();
    if (app.got_subcommand("render")) return render();
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("map")) return map();
    if (app.got_subcommand("replay")) return replay();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "vbic: internal error: out of memory\n");
    return vbic::app::kExitInternal;
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "vbic: I/O error: %s\n", e.what());
    return vbic::app::kExitInternal;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "vbic: error: %s\n", e.what());
    return vbic::app::kExitBadInput;
  } catch (const std::logic_error& e) {
    std::fprintf(stderr, "vbic: internal error: %s\n", e.what());
    return vbic::app::kExitInternal;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "vbic: error: %s\n", e.what());
    return vbic::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vbic: internal error: %s\n", e.what());
    return vbic::app::kExitInternal;
  } catch (...) {
    std::fprintf(stderr, "vbic: internal error: an unknown exception\n");
    return vbic::app::kExitInternal;
  }
  return 0;
}
