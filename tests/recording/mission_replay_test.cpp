// A whole mission recorded in the simulator and replayed through the runtime alone: every
// rotor command and phase change comes back bit for bit; a recording that was changed is
// caught where it was changed; a folder that holds no mission is refused.
#include "vbic/recording/mission_replay.hpp"

#include "vbic/scenario/scenario_file.hpp"
#include "vbic/scenario/mission.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;

// Recorded once per test process, in a folder of its own: ctest runs each test as a process of
// its own, side by side, and two of them writing one folder clobbered each other's recording.
const fs::path& recorded_mission() {
  static const fs::path dir = [] {
    static const fs::path root = fs::temp_directory_path() / ("vbic_mission_replay_test_" + std::to_string(::getpid()));
    fs::remove_all(root);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(root, ec);  // 10 MB a run: not left behind in /tmp
    });
    scenario::MissionOptions options;
    options.out_dir = root / "run";
    options.record_dir = root / "recording";
    const scenario::MissionResult result =
        scenario::run_mission(scenario::load_scenario_file("tests/scenario/data/quick_half_cylinder.yaml"), options);
    EXPECT_EQ(result.status, "ok") << result.message;
    return options.record_dir;
  }();
  return dir;
}

TEST(MissionReplay, GivesEveryCommandAndPhaseBackBitForBit) {
  const MissionReplay replay = replay_mission(recorded_mission());
  EXPECT_TRUE(replay.identical()) << replay.first_difference();
  EXPECT_GT(replay.commands.commands_recorded, 5000);  // 35 s at 200 Hz
  EXPECT_EQ(replay.commands.commands_replayed, replay.commands.commands_recorded);
  EXPECT_EQ(replay.phase_changes_recorded, 8);  // takeoff … retreat, with the approach's contact part
  EXPECT_EQ(replay.outcome.status, autonomy::PhaseStatus::ok) << replay.outcome.message;
}

// One motion-capture sample moved by a millimetre, half-way through: the controller's command
// in that period is no longer the recorded one, and the replay says so.
TEST(MissionReplay, CatchesARecordingThatWasChanged) {
  const fs::path changed = fs::temp_directory_path() / ("vbic_mission_replay_changed_" + std::to_string(::getpid()));
  fs::remove_all(changed);
  fs::copy(recorded_mission(), changed, fs::copy_options::recursive);
  const fs::path mocap = changed / "mav0" / "mocap0" / "data.csv";
  std::vector<std::string> lines;
  {
    std::ifstream in(mocap);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_GT(lines.size(), 100u);
  std::string& row = lines[lines.size() / 2];
  std::vector<std::string> cells;
  std::stringstream split(row);
  for (std::string cell; std::getline(split, cell, ',');) cells.push_back(cell);
  ASSERT_EQ(cells.size(), 21u);
  ASSERT_EQ(cells[2], "1") << "a delivered sample";
  cells[12] = std::to_string(std::stod(cells[12]) + 1e-3);  // p_WB_x
  row.clear();
  for (std::size_t k = 0; k < cells.size(); ++k) row += (k ? "," : "") + cells[k];
  {
    std::ofstream out(mocap);
    for (const std::string& line : lines) out << line << '\n';
  }
  const MissionReplay replay = replay_mission(changed);
  EXPECT_FALSE(replay.identical());
  EXPECT_GT(replay.commands.commands_differing, 0);
  EXPECT_FALSE(replay.first_difference().empty());
  fs::remove_all(changed);
}

TEST(MissionReplay, RefusesAFolderWithoutAMission) {
  const fs::path empty = fs::temp_directory_path() / ("vbic_mission_replay_empty_" + std::to_string(::getpid()));
  fs::create_directories(empty / "mav0");
  try {
    (void)replay_mission(empty);
    ADD_FAILURE() << "replayed a folder without a mission";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mission.yaml"), std::string::npos) << e.what();
  }
  fs::remove_all(empty);
}

}  // namespace
}  // namespace vbic::recording
