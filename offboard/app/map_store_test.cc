// MapStore on real directories with real known-map archives (offboard/world_model/
// known_map.h): names, atomic placement, replacing, racing saves, failed saves, listing.
#include "offboard/app/map_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/world_model/known_map.h"

namespace avs::offboard::app {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class MapStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::path(::testing::TempDir()) /
            absl::StrCat("map_store_", ::testing::UnitTest::GetInstance()->current_test_info()->name(), "_", getpid()))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    auto grid = mapping::OccupancyGrid::Create({});
    ASSERT_TRUE(grid.ok());
    std::vector<mapping::Vec2> walls;
    for (double t = -2.0; t <= 2.0; t += 0.03) walls.push_back({t, 1.5}), walls.push_back({t, -1.5});
    ASSERT_TRUE(grid->InsertRays({0, 0}, walls, {}).ok());
    grid_.emplace(std::move(*grid));
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Writes a real archive (the grid only) whose manifest carries `stamp_s`.
  std::function<absl::Status(const std::string&)> Writer(double stamp_s) const {
    return [this, stamp_s](const std::string& dir) {
      world_model::KnownMapContents c;
      c.grid = &*grid_;
      c.stamp_s = stamp_s;
      return world_model::SaveKnownMap(dir, c);
    };
  }
  // The saved stamp of the archive `name`, read through the store.
  double StampOf(MapStore& store, const std::string& name) const {
    double stamp = -1;
    absl::Status s = store.Read(name, [&](const std::string& dir) -> absl::Status {
      absl::StatusOr<world_model::KnownMap> map = world_model::LoadKnownMap(dir, {});
      if (!map.ok()) return map.status();
      stamp = map->manifest.saved_stamp_s.value_or(-2);
      return absl::OkStatus();
    });
    EXPECT_TRUE(s.ok()) << s;
    return stamp;
  }
  // Entries of the maps directory, hidden ones included.
  std::vector<std::string> Entries() const {
    std::vector<std::string> out;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

  std::string dir_;
  std::optional<mapping::OccupancyGrid> grid_;
};

TEST_F(MapStoreTest, SavesAnArchiveUnderItsNameAndListsIt) {
  MapStore store(dir_);
  absl::StatusOr<SavedMapFiles> saved = store.Save("floor3_2024-05-01.a", false, Writer(12.5));
  ASSERT_TRUE(saved.ok()) << saved.status();
  EXPECT_EQ(saved->path, dir_ + "/floor3_2024-05-01.a");
  EXPECT_FALSE(saved->replaced);
  std::vector<std::string> names;
  uint64_t sum = 0;
  for (const auto& [name, size] : saved->files) {
    names.push_back(name);
    EXPECT_EQ(size, fs::file_size(fs::path(saved->path) / name)) << name;
    sum += size;
  }
  EXPECT_THAT(names, ::testing::ElementsAre("grid.logodds", "grid.pgm", "grid.yaml", "known_map.yaml"));
  EXPECT_EQ(saved->total_bytes, sum);
  EXPECT_EQ(Entries(), std::vector<std::string>{"floor3_2024-05-01.a"}) << "no temporary directory is left";
  EXPECT_EQ(StampOf(store, "floor3_2024-05-01.a"), 12.5);

  const std::vector<SavedMapEntry> list = store.List();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "floor3_2024-05-01.a");
  EXPECT_EQ(list[0].total_bytes, sum);
  ASSERT_TRUE(list[0].manifest.ok()) << list[0].manifest.status();
  EXPECT_EQ(*list[0].manifest->saved_stamp_s, 12.5);
}

TEST_F(MapStoreTest, AnExistingNameIsKeptUnlessOverwriteReplacesItWhole) {
  MapStore store(dir_);
  ASSERT_TRUE(store.Save("office", false, Writer(1.0)).ok());
  bool wrote = false;
  absl::StatusOr<SavedMapFiles> again = store.Save("office", false, [&](const std::string&) {
    wrote = true;
    return absl::OkStatus();
  });
  EXPECT_EQ(again.status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(again.status().message(), HasSubstr("set overwrite"));
  EXPECT_FALSE(wrote) << "nothing is written for a name that is taken";
  EXPECT_EQ(StampOf(store, "office"), 1.0);

  absl::StatusOr<SavedMapFiles> replaced = store.Save("office", true, Writer(2.0));
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  EXPECT_TRUE(replaced->replaced);
  EXPECT_EQ(StampOf(store, "office"), 2.0);
  EXPECT_EQ(Entries(), std::vector<std::string>{"office"}) << "the old archive is removed";
}

TEST_F(MapStoreTest, BadNamesAreRefusedBeforeAnythingIsWritten) {
  MapStore store(dir_);
  for (const std::string& name : std::vector<std::string>{"", ".", "..", "../escape", "a/b", "/etc", ".hidden", "with space", "tab\tname",
                                 "naïve", std::string(129, 'x')}) {
    bool wrote = false;
    absl::StatusOr<SavedMapFiles> s = store.Save(name, true, [&](const std::string&) {
      wrote = true;
      return absl::OkStatus();
    });
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << "'" << name << "'";
    EXPECT_FALSE(wrote) << name;
    EXPECT_EQ(store.Read(name, [](const std::string&) { return absl::OkStatus(); }).code(),
              absl::StatusCode::kInvalidArgument)
        << name;
  }
  EXPECT_TRUE(store.Save(std::string(128, 'x'), false, Writer(1)).ok());
  EXPECT_TRUE(Entries().size() == 1u);
}

TEST_F(MapStoreTest, AFailedSaveLeavesNothingAndKeepsTheOldArchive) {
  MapStore store(dir_);
  ASSERT_TRUE(store.Save("kept", false, Writer(1.0)).ok());
  absl::StatusOr<SavedMapFiles> failed = store.Save("kept", true, [](const std::string& dir) {
    std::ofstream(dir + "/grid.yaml") << "half written";
    return absl::FailedPreconditionError("no laser scan mapped yet");
  });
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(StampOf(store, "kept"), 1.0);
  EXPECT_EQ(store.Save("fresh", false, [](const std::string&) { return absl::InternalError("disk full"); })
                .status()
                .code(),
            absl::StatusCode::kInternal);
  EXPECT_EQ(Entries(), std::vector<std::string>{"kept"});
  EXPECT_EQ(store.Read("fresh", [](const std::string&) { return absl::OkStatus(); }).code(),
            absl::StatusCode::kNotFound);
}

// Two saves of one new name whose writes overlap: exactly one archive lands, the other
// save is told the name was taken meanwhile (the rename into place is the atomic check).
TEST_F(MapStoreTest, OfTwoRacingSavesOfOneNameExactlyOneWins) {
  MapStore store(dir_);
  std::mutex mu;
  std::condition_variable cv;
  int writing = 0;
  auto writer = [&](double stamp) {
    return [&, stamp](const std::string& dir) {
      {
        std::unique_lock<std::mutex> lock(mu);
        ++writing;
        cv.notify_all();
        cv.wait(lock, [&] { return writing == 2; });  // both passed the early check
      }
      return Writer(stamp)(dir);
    };
  };
  absl::StatusOr<SavedMapFiles> a = absl::UnknownError(""), b = absl::UnknownError("");
  std::thread ta([&] { a = store.Save("race", false, writer(1.0)); });
  std::thread tb([&] { b = store.Save("race", false, writer(2.0)); });
  ta.join();
  tb.join();
  ASSERT_NE(a.ok(), b.ok()) << a.status() << " / " << b.status();
  const absl::Status& lost = a.ok() ? b.status() : a.status();
  EXPECT_EQ(lost.code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(lost.message(), HasSubstr("meanwhile"));
  EXPECT_EQ(StampOf(store, "race"), a.ok() ? 1.0 : 2.0);
  EXPECT_EQ(Entries(), std::vector<std::string>{"race"});
}

// A reader through the store loads one whole archive while another thread keeps replacing it.
TEST_F(MapStoreTest, LoadsThroughTheStoreNeverSeeAReplacementHalfDone) {
  MapStore store(dir_);
  ASSERT_TRUE(store.Save("busy", false, Writer(0.0)).ok());
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int k = 1; k <= 20; ++k) ASSERT_TRUE(store.Save("busy", true, Writer(k)).ok());
    stop = true;
  });
  int loads = 0;
  while (!stop || loads < 5) {
    EXPECT_GE(StampOf(store, "busy"), 0.0);
    ++loads;
  }
  writer.join();
  EXPECT_EQ(StampOf(store, "busy"), 20.0);
  EXPECT_EQ(Entries(), std::vector<std::string>{"busy"});
}

TEST_F(MapStoreTest, ListReportsArchivesThatDoNotReadAndSkipsWhatIsNotAMap) {
  MapStore store(dir_);
  ASSERT_TRUE(store.Save("good", false, Writer(3.0)).ok());
  fs::create_directory(dir_ + "/empty");
  fs::create_directory(dir_ + "/.good.saving-1-1");  // a save interrupted by a crash
  std::ofstream(dir_ + "/notes.txt") << "not a map";
  fs::create_directory(dir_ + "/broken");
  std::ofstream(dir_ + "/broken/known_map.yaml") << "format: avs_known_map\nversion: 7\n";
  const std::vector<SavedMapEntry> list = store.List();
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].name, "broken");
  EXPECT_THAT(list[0].manifest.status().message(), HasSubstr("broken/known_map.yaml:2:10: version"));
  EXPECT_EQ(list[1].name, "empty");
  EXPECT_THAT(list[1].manifest.status().message(), HasSubstr("empty/known_map.yaml: cannot open"));
  EXPECT_EQ(list[2].name, "good");
  EXPECT_TRUE(list[2].manifest.ok());
}

}  // namespace
}  // namespace avs::offboard::app
