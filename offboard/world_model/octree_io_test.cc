#include "offboard/world_model/octree_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "offboard/world_model/map_export.h"

namespace avs::offboard::world_model {
namespace {

using ::testing::HasSubstr;

// A small room: free space swept by rays, occupied walls and a table top.
octomap::OcTree MakeTree() {
  octomap::OcTree tree(0.1);
  for (double x = -1.0; x <= 1.0; x += 0.1) {
    for (double y = -1.0; y <= 1.0; y += 0.1) {
      tree.insertRay(octomap::point3d(0, 0, 1.0f), octomap::point3d(static_cast<float>(x), static_cast<float>(y), 0.0f));
    }
  }
  for (double x = 0.2; x <= 0.6; x += 0.05) tree.updateNode(octomap::point3d(static_cast<float>(x), 0.3f, 0.75f), true);
  return tree;
}

using LeafMap = std::map<std::tuple<int, int, int, int>, float>;  // key and depth -> log-odds
LeafMap Leaves(const octomap::OcTree& tree) {
  LeafMap out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    out[{it.getKey()[0], it.getKey()[1], it.getKey()[2], static_cast<int>(it.getDepth())}] = it->getLogOdds();
  }
  return out;
}

TEST(OcTreeIoTest, FullFileReadsBackEveryNodeExactly) {
  const octomap::OcTree tree = MakeTree();
  auto bytes = OcTreeToFullFile(tree);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  octomap::OcTree back(0.05);
  auto format = ReadOcTreeFile(*bytes, "room.ot", &back);
  ASSERT_TRUE(format.ok()) << format.status();
  EXPECT_EQ(*format, OcTreeFileFormat::kFull);
  EXPECT_DOUBLE_EQ(back.getResolution(), 0.1);
  EXPECT_EQ(back.size(), tree.size());
  EXPECT_EQ(Leaves(back), Leaves(tree));
}

TEST(OcTreeIoTest, BinaryFileKeepsTheStructureAndTheMaximumLikelihoodStates) {
  const octomap::OcTree tree = MakeTree();
  auto bytes = OcTreeToBinary(tree);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  octomap::OcTree back(0.1);
  back.setClampingThresMax(0.9);
  auto format = ReadOcTreeFile(*bytes, "room.bt", &back);
  ASSERT_TRUE(format.ok()) << format.status();
  EXPECT_EQ(*format, OcTreeFileFormat::kBinary);
  EXPECT_EQ(back.size(), tree.size());
  const LeafMap a = Leaves(tree), b = Leaves(back);
  ASSERT_EQ(a.size(), b.size());
  int occupied = 0;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    ASSERT_EQ(ia->first, ib->first);
    EXPECT_EQ(ia->second > 0, ib->second > 0);
    if (ib->second > 0) {
      EXPECT_FLOAT_EQ(ib->second, back.getClampingThresMaxLog()) << "occupied leaves at the receiver's clamping";
      ++occupied;
    }
  }
  EXPECT_GT(occupied, 5);
}

std::string Error(const std::string& bytes, const std::string& name = "map.bt") {
  octomap::OcTree tree(0.1);
  auto format = ReadOcTreeFile(bytes, name, &tree);
  EXPECT_FALSE(format.ok());
  EXPECT_EQ(tree.size(), 0u) << "nothing is read from a bad stream";
  return std::string(format.status().message());
}

TEST(OcTreeIoTest, EveryTruncationOfAFileIsRefusedWithTheByteItEndsAt) {
  auto bt = OcTreeToBinary(MakeTree());
  auto ot = OcTreeToFullFile(MakeTree());
  ASSERT_TRUE(bt.ok() && ot.ok());
  for (const std::string* bytes : {&*bt, &*ot}) {
    const size_t data = bytes->find("data\n") + 5;
    for (size_t n = 0; n < bytes->size(); n += (n < data ? 1 : 7)) {
      const std::string message = Error(bytes->substr(0, n));
      if (n > data) {
        EXPECT_THAT(message, HasSubstr("truncated")) << n;
      }
    }
  }
  // The last record is the last two bytes.
  EXPECT_THAT(Error(bt->substr(0, bt->size() - 1)), HasSubstr(absl::StrCat("map.bt: byte ", bt->size() - 2, ": truncated")));
}

TEST(OcTreeIoTest, MalformedHeadersAndDataNameTheLineOrByte) {
  auto bt = OcTreeToBinary(MakeTree());
  ASSERT_TRUE(bt.ok());
  const size_t data = bt->find("data\n") + 5;
  const std::string body = bt->substr(data);
  const std::string header = "# Octomap OcTree binary file\nid OcTree\n";
  const std::string size = absl::StrCat("size ", MakeTree().size(), "\n");
  EXPECT_THAT(Error("P5\n"), HasSubstr("map.bt: line 1: not an OctoMap file"));
  EXPECT_THAT(Error(header + "size 12x\nres 0.1\ndata\n" + body), HasSubstr("map.bt: line 3: size: expected a node count"));
  EXPECT_THAT(Error(header + size + "res -1\ndata\n" + body), HasSubstr("line 4: res: expected a resolution"));
  EXPECT_THAT(Error(header + size + "res nan\ndata\n" + body), HasSubstr("line 4: res"));
  EXPECT_THAT(Error(header + size + "colour red\nres 0.1\ndata\n" + body),
              HasSubstr("line 4: colour: unknown header keyword"));
  EXPECT_THAT(Error("# Octomap OcTree binary file\nid ColorOcTree\n" + size + "res 0.1\ndata\n" + body),
              HasSubstr("line 2: id: expected an OcTree"));
  EXPECT_THAT(Error(header + "res 0.1\ndata\n" + body), HasSubstr("the header lacks size"));
  EXPECT_THAT(Error(header + "size 3\nres 0.1\ndata\n" + body), HasSubstr("the header says 3"));
  EXPECT_THAT(Error(header + size + "res 0.1\ndata\n" + body + "xyz"), HasSubstr("3 bytes after the tree's data"));
  // Every child an inner node: octomap itself would recurse below the finest level.
  EXPECT_THAT(Error(header + "size 100000000\nres 0.1\ndata\n" + std::string(40, '\xff')),
              HasSubstr("below the finest level"));
  // A .ot whose root has a NaN log-odds.
  const float nan = std::nanf("");
  std::string ot_data(reinterpret_cast<const char*>(&nan), 4);
  ot_data.push_back('\0');
  EXPECT_THAT(Error("# Octomap OcTree file\nid OcTree\nsize 1\nres 0.1\ndata\n" + ot_data, "map.ot"),
              HasSubstr("map.ot: byte 52: a node's log-odds is not finite"));
}

TEST(OcTreeIoTest, TheReceivingTreeMustBeEmpty) {
  auto bt = OcTreeToBinary(MakeTree());
  ASSERT_TRUE(bt.ok());
  octomap::OcTree tree = MakeTree();
  EXPECT_THAT(std::string(ReadOcTreeFile(*bt, "x.bt", &tree).status().message()), HasSubstr("must be empty"));
  EXPECT_FALSE(ReadOcTreeFile(*bt, "x.bt", nullptr).ok());
}

}  // namespace
}  // namespace avs::offboard::world_model
