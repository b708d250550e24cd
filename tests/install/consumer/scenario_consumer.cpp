// vbic::scenario from the installed package: a bundled scenario file (share/vbic) read and turned
// into what the robot is told, and the version header's version against the package's.
#include <vbic/scenario/mission.hpp>
#include <vbic/scenario/scenario_file.hpp>
#include <vbic/version.hpp>

#include <cstdio>
#include <cstring>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: scenario_consumer SCENARIO.yaml PACKAGE_VERSION\n");
    return 2;
  }
  if (std::strcmp(vbic::kVersion, argv[2]) != 0) {
    std::fprintf(stderr, "scenario_consumer: vbic/version.hpp says %s, the package %s\n", vbic::kVersion, argv[2]);
    return 1;
  }
  try {
    const vbic::scenario::ScenarioFile scenario = vbic::scenario::load_scenario_file(argv[1], {"seed=7"});
    const vbic::autonomy::MissionParams params = vbic::scenario::mission_params(scenario);
    (void)params;
    if (scenario.seed != 7) {
      std::fprintf(stderr, "scenario_consumer: --set seed=7 gave seed %llu\n", static_cast<unsigned long long>(scenario.seed));
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scenario_consumer: %s\n", e.what());
    return 1;
  }
  std::printf("scenario_consumer: %s read (vbic %s)\n", argv[1], vbic::kVersion);
  return 0;
}
