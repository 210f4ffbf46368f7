// Every YAML file the repo ships is loaded by the program that reads it, with that
// program's schema (DESIGN.md §7: configs have typed schemas). A new config that no
// loader claims fails here, so nothing ships unchecked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "offboard/app/server_config.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "onboard/app/robot_config.h"
#include "tools/sim/world/world_file.h"

namespace avs::testing {
namespace {

namespace fs = std::filesystem;

// The loader for a repo-relative path, or nullptr if the file is no config of ours.
std::function<absl::Status(const std::string&)> LoaderFor(const std::string& path, bool* ours) {
  *ours = true;
  if (path == "firmware_config/models/models.yaml") {
    // Written by avs-modelgen; the model-images test regenerates it and the images
    // and requires them byte-for-byte equal to what is committed.
    *ours = false;
    return nullptr;
  }
  if (path == "offboard/knowledge/commonsense.yaml") {
    return [](const std::string& p) { return offboard::knowledge::LoadKnowledge(p).status(); };
  }
  if (path == "offboard/knowledge/learned.yaml") {
    return [](const std::string& p) {
      return offboard::knowledge::LoadKnowledge(offboard::knowledge::kDefaultCommonsensePath, p).status();
    };
  }
  if (path.rfind("offboard/knowledge/training_floors/", 0) == 0) {  // annotated floor plans, world schema
    return [](const std::string& p) { return sim::LoadWorld(p).status(); };
  }
  if (path == "offboard/place_properties/models/place_classifiers.yaml") {
    // The classifiers' index: loading it loads and checks the SVMs it names against the
    // default knowledge's class names.
    return [](const std::string& p) -> absl::Status {
      absl::StatusOr<offboard::knowledge::Knowledge> k = offboard::knowledge::LoadKnowledge();
      if (!k.ok()) return k.status();
      return offboard::place_properties::LoadPlaceClassifiers(fs::path(p).parent_path().string(), *k).status();
    };
  }
  if (path.rfind("firmware_config/", 0) == 0) {
    return [](const std::string& p) { return onboard::app::LoadRobotConfig(p).status(); };
  }
  if (path == "offboard/app/server.yaml") {
    return [](const std::string& p) { return offboard::app::LoadServerConfig(p).status(); };
  }
  if (path.rfind("tools/sim/worlds/", 0) == 0) {
    return [](const std::string& p) { return sim::LoadWorld(p).status(); };
  }
  // buf's own configuration: `buf lint` (the buf_lint test) reads and checks it.
  if (path == "protos/buf.yaml") *ours = false;
  return nullptr;
}

std::vector<std::string> ShippedYaml() {
  // The files git tracks (a clean checkout is what ships); fall back to a walk.
  std::vector<std::string> files;
  if (FILE* p = popen("git ls-files -- '*.yaml' '*.yml' 2>/dev/null", "r")) {
    char line[4096];
    while (fgets(line, sizeof line, p) != nullptr) {
      std::string s(line);
      while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
      if (!s.empty() && fs::exists(s)) files.push_back(s);
    }
    pclose(p);
  }
  if (!files.empty()) return files;
  for (const char* root : {"firmware_config", "offboard", "onboard", "protos", "tools/sim"}) {
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".yaml" || ext == ".yml")) files.push_back(e.path().string());
    }
  }
  return files;
}

TEST(ShippedConfigsTest, EveryShippedYamlLoadsWithItsSchema) {
  const std::vector<std::string> files = ShippedYaml();
  int loaded = 0;
  for (const std::string& file : files) {
    bool ours = false;
    auto loader = LoaderFor(file, &ours);
    if (!ours) continue;
    ASSERT_TRUE(loader != nullptr) << file << ": no loader claims this config; add it to LoaderFor";
    const absl::Status status = loader(file);
    EXPECT_TRUE(status.ok()) << file << ": " << status.message();
    ++loaded;
  }
  // robot.yaml, server.yaml and the two worlds at least.
  EXPECT_GE(loaded, 4);
}

}  // namespace
}  // namespace avs::testing
