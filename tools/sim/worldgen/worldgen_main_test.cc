// avs-worldgen as a program: output, --out, the exit-code contract (0 ok,
// 1 runtime failure, 2 bad usage), and that the command in a world's header
// regenerates it byte for byte.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/process.h"
#include "tools/sim/world/world_file.h"
#include "tools/sim/worldgen/worldgen.h"

namespace avs::sim::worldgen {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Result {
  int code = -1;
  std::string out, err;
};

Result Worldgen(std::vector<std::string> args) {
  args.insert(args.begin(), avs::testing::BinPath("avs-worldgen"));
  const std::string dir = avs::testing::MakeTempDir();
  Result run;
  {
    avs::testing::Process p(args, dir, "worldgen");
    run.code = p.Wait(std::chrono::seconds(60)).value_or(-1);
    run.out = p.Stdout();
    run.err = p.Stderr();
  }
  std::filesystem::remove_all(dir);
  return run;
}

std::vector<std::string> Split(const std::string& command) {
  std::istringstream in(command);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

TEST(SimWorldgenMainTest, Help) {
  const Result r = Worldgen({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("usage: avs-worldgen --seed N --rooms K --layout"));
  EXPECT_THAT(r.out, HasSubstr("--closed-doors"));
  EXPECT_THAT(r.out, HasSubstr("two_corridors_lobby"));
}

TEST(SimWorldgenMainTest, WritesTheLibrarysWorldToStdoutAndFile) {
  WorldGenOptions o;
  o.seed = 31;
  o.rooms = 9;
  o.layout = Layout::kLShaped;
  o.closed_door_fraction = 0.25;
  auto expected = GenerateWorld(o);
  ASSERT_TRUE(expected.ok()) << expected.status();

  const Result r = Worldgen({"--seed", "31", "--rooms", "9", "--layout", "l_shaped", "--closed-doors", "0.25"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, expected->yaml);

  const std::string dir = avs::testing::MakeTempDir();
  const std::string path = dir + "/floor.yaml";
  const Result f = Worldgen({"--seed=31", "--rooms=9", "--layout=l_shaped", "--closed-doors=0.25", "--out", path});
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_TRUE(f.out.empty());
  EXPECT_EQ(avs::testing::ReadFile(path), expected->yaml);
  auto loaded = LoadWorld(path);
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  std::filesystem::remove_all(dir);
}

TEST(SimWorldgenMainTest, HeaderCommandRegeneratesTheSameBytes) {
  const Result first = Worldgen({"--seed", "5", "--rooms", "13", "--layout", "two_corridors_lobby", "--inner-rooms", "0.3",
                              "--kitchens", "2", "--no-vary-appearance", "--name", "my_floor"});
  ASSERT_EQ(first.code, 0) << first.err;
  const std::string marker = "#   avs-worldgen ";
  const size_t at = first.out.find(marker);
  ASSERT_NE(at, std::string::npos) << first.out.substr(0, 400);
  const std::string command = first.out.substr(at + 4, first.out.find('\n', at) - at - 4);
  std::vector<std::string> args = Split(command);
  ASSERT_GT(args.size(), 1u);
  args.erase(args.begin());  // the program name
  const Result again = Worldgen(args);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.out, first.out);
  EXPECT_THAT(first.out, HasSubstr("\nname: my_floor\n"));
}

TEST(SimWorldgenMainTest, BadUsageExitsTwo) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--rooms", "5", "--layout", "l_shaped"}, "--seed is required"},
      {{"--seed", "1", "--layout", "l_shaped"}, "--rooms is required"},
      {{"--seed", "1", "--rooms", "5"}, "--layout is required"},
      {{"--seed", "1", "--rooms", "5", "--layout", "circular"}, "unknown layout 'circular'"},
      {{"--seed", "1", "--rooms", "0", "--layout", "l_shaped"}, "--rooms: must be in [1, 200]"},
      {{"--seed", "1", "--rooms", "201", "--layout", "l_shaped"}, "--rooms"},
      {{"--seed", "1", "--rooms", "five", "--layout", "l_shaped"}, "bad value 'five'"},
      {{"--seed", "-3", "--rooms", "5", "--layout", "l_shaped"}, "--seed: must be 0 or more"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--closed-doors", "1.5"}, "closed-doors"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--closed-doors", "nan"}, "closed-doors"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--inner-rooms", "0.9"}, "inner-rooms"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--kitchens", "6"}, "only 5"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--restrooms", "-2"}, "--restrooms"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--name", "a b"}, "name"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "--frobnicate"}, "unknown flag '--frobnicate'"},
      {{"--seed", "1", "--rooms", "5", "--layout", "l_shaped", "extra"}, "unexpected argument 'extra'"},
      {{"--seed"}, "needs a value"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = Worldgen(args);
    EXPECT_EQ(r.code, 2) << message;
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_THAT(r.err, StartsWith("avs-worldgen: ")) << message;
    EXPECT_TRUE(r.out.empty()) << message;
  }
}

TEST(SimWorldgenMainTest, UnwritableOutputExitsOne) {
  const Result r = Worldgen({"--seed", "1", "--rooms", "3", "--layout", "double_loaded", "--out",
                          "/nonexistent-dir/sub/floor.yaml"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent-dir/sub/floor.yaml: cannot write the world file"));
}

}  // namespace
}  // namespace avs::sim::worldgen
