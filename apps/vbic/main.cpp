// vbic: vision-based impedance control — command-line front end.
#include "commands.hpp"
#include "map_command.hpp"

#include "vbic/version.hpp"

#include <cstdio>
#include <exception>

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
  try {
    if (app.got_subcommand("project")) return project();
    if (app.got_subcommand("render")) return render();
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("map")) return map();
    if (app.got_subcommand("replay")) return replay();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vbic: error: %s\n", e.what());
    return vbic::app::kExitBadInput;
  }
  return 0;
}
