// libFuzzer target for world files (DESIGN.md §10): any input either loads or is
// rejected with a status; a world that loads can be scanned and driven in.
// Seed corpus: tools/sim/worlds/*.yaml.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 16)) return 0;
  auto world = avs::sim::ParseWorld(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  if (!world.ok()) return 0;
  avs::sim::LaserSim laser(avs::sim::LaserOptions{}, 1);
  (void)laser.Scan(*world, world->robot_start(), 0.0);
  avs::sim::DiffDriveRobot robot(avs::sim::DiffDriveOptions{}, world->robot_start(), 1);
  robot.SetWheelVelocityCommand(10, 9);
  for (int k = 0; k < 10; ++k) robot.Step(*world, 0.01);
  return 0;
}
