// avs-learn-knowledge as a program: the committed learned.yaml is exactly what the documented
// command produces (README.md), and bad input gives exit code 2 with file and line.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace {

using ::testing::HasSubstr;

std::string Binary() {
  if (const char* dir = std::getenv("AVS_BIN_DIR")) return std::string(dir) + "/avs-learn-knowledge";
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "avs-learn-knowledge").string();
}

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result RunTool(const std::string& args) {
  Result r;
  FILE* pipe = popen(absl::StrCat(Binary(), " ", args, " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The regeneration command of offboard/knowledge/README.md, minus the program path.
constexpr char kRegenerate[] =
    "--out offboard/knowledge/learned.yaml offboard/knowledge/training_floors/l_wing.yaml "
    "offboard/knowledge/training_floors/open_plan.yaml offboard/knowledge/training_floors/small_lab.yaml "
    "offboard/knowledge/training_floors/wing_a.yaml";

TEST(AvsLearnKnowledge, CommittedLearnedYamlIsUpToDate) {
  const Result r = RunTool(absl::StrCat(kRegenerate, " --check"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is up to date (74 rooms"));
}

TEST(AvsLearnKnowledge, CheckNoticesADifference) {
  const std::string tmp = ::testing::TempDir() + "/learned_copy.yaml";
  std::filesystem::copy_file("offboard/knowledge/learned.yaml", tmp, std::filesystem::copy_options::overwrite_existing);
  // Counting over one floor only gives other numbers.
  const Result r = RunTool(absl::StrCat("--check --out ", tmp, " offboard/knowledge/training_floors/wing_a.yaml"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is not what this command produces"));
}

TEST(AvsLearnKnowledge, WritesAFileThatCountsTheShippedWorlds) {
  const std::string out = ::testing::TempDir() + "/learned_sim.yaml";
  const Result r = RunTool(absl::StrCat("--out ", out, " tools/sim/worlds/cas_floor.yaml tools/sim/worlds/three_rooms.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("rooms_counted: 19"));
  EXPECT_THAT(text, HasSubstr("connections_counted: 17"));  // cas_floor's meeting room has two doors
  // 14 offices, 2 corridors, 2 kitchens, 1 meeting room.
  EXPECT_THAT(text, HasSubstr("# counts: 2 14 2 1 0 0 0"));
}

TEST(AvsLearnKnowledge, BadInputExitsTwoNamingTheFile) {
  const std::string bad = ::testing::TempDir() + "/bad_world.yaml";
  {
    std::ofstream f(bad);
    f << "name: bad\nrooms:\n  - {id: r, category: lab, polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]}\n"
         "robot: {start: [1, 1, 0]}\n";
  }
  Result r = RunTool(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(absl::StrCat(bad, ":3:")));
  EXPECT_THAT(r.output, HasSubstr("rooms[0].category"));

  r = RunTool("offboard/knowledge/training_floors/no_such_floor.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no_such_floor.yaml"));

  r = RunTool("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no world files given"));

  r = RunTool("--smoothing nope tools/sim/worlds/three_rooms.yaml");
  EXPECT_EQ(r.exit_code, 2);

  r = RunTool("--commonsense /nonexistent.yaml tools/sim/worlds/three_rooms.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent.yaml"));
}

TEST(AvsLearnKnowledge, HelpExitsZero) {
  const Result r = RunTool("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("usage: avs-learn-knowledge"));
}

}  // namespace
