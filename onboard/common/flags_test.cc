#include "onboard/common/flags.h"

#include <gtest/gtest.h>

namespace avs::common {
namespace {

struct Fixture {
  std::string server = "127.0.0.1:50051";
  double rate = 10;
  int64_t count = 1;
  bool verbose = false;
  FlagParser parser{"prog", "prog [flags]", "A test program."};
  Fixture() {
    parser.AddString("server", &server, "server address");
    parser.AddDouble("rate", &rate, "rate, Hz");
    parser.AddInt("count", &count, "count");
    parser.AddBool("verbose", &verbose, "chatty");
  }
};

TEST(FlagsTest, ParsesBothFormsAndPositionals) {
  Fixture f;
  int code = -1;
  ASSERT_TRUE(f.parser.Parse({"--server=host:1", "--rate", "2.5", "list", "--count=7", "--verbose", "x"}, &code));
  EXPECT_EQ(f.server, "host:1");
  EXPECT_DOUBLE_EQ(f.rate, 2.5);
  EXPECT_EQ(f.count, 7);
  EXPECT_TRUE(f.verbose);
  EXPECT_TRUE(f.parser.WasSet("rate"));
  EXPECT_EQ(f.parser.positional(), (std::vector<std::string>{"list", "x"}));
}

TEST(FlagsTest, FlagsOnlyRejectsAPositionalAsBadUsage) {
  Fixture f;
  int code = -1;
  std::string a0 = "prog", a1 = "--rate=3", a2 = "stray";
  char* argv[] = {a0.data(), a1.data(), a2.data()};
  EXPECT_FALSE(f.parser.ParseFlagsOnly(3, argv, &code));
  EXPECT_EQ(code, 2);
  Fixture g;
  EXPECT_TRUE(g.parser.ParseFlagsOnly(2, argv, &code));
  EXPECT_DOUBLE_EQ(g.rate, 3);
}

TEST(FlagsTest, NegativeNumbersArePositional) {
  Fixture f;
  int code = -1;
  ASSERT_TRUE(f.parser.Parse({"goto", "6.5", "-2.5", "-.5", "--rate", "-3"}, &code));
  EXPECT_EQ(f.parser.positional(), (std::vector<std::string>{"goto", "6.5", "-2.5", "-.5"}));
  EXPECT_DOUBLE_EQ(f.rate, -3);
  Fixture g;
  EXPECT_FALSE(g.parser.Parse({"-x"}, &code));
  EXPECT_EQ(code, 2);
}

TEST(FlagsTest, NegatedBool) {
  Fixture f;
  f.verbose = true;
  int code = -1;
  ASSERT_TRUE(f.parser.Parse({"--no-verbose"}, &code));
  EXPECT_FALSE(f.verbose);
}

TEST(FlagsTest, BadUsageExitsTwo) {
  for (std::vector<std::string> args : {std::vector<std::string>{"--bogus"}, {"--rate=fast"},
                                        {"--rate=nan"}, {"--count"}, {"-x"}}) {
    Fixture f;
    int code = -1;
    EXPECT_FALSE(f.parser.Parse(args, &code)) << args[0];
    EXPECT_EQ(code, 2) << args[0];
  }
}

TEST(FlagsTest, HelpExitsZero) {
  Fixture f;
  int code = -1;
  EXPECT_FALSE(f.parser.Parse({"--help"}, &code));
  EXPECT_EQ(code, 0);
  EXPECT_NE(f.parser.Help().find("--server=VALUE"), std::string::npos);
}

}  // namespace
}  // namespace avs::common
