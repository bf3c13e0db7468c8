// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/file.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <string>

namespace kerf {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("kerf-file-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(File, WritesAtomicallyAndLeavesNoTemporaries) {
  const fs::path d = fresh_dir("atomic");
  const std::string out = (d / "out.json").string();
  ASSERT_TRUE(write_file_atomic(out, "first"));
  ASSERT_TRUE(write_file_atomic(out, "second"));
  EXPECT_EQ(slurp(out), "second");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
  fs::remove_all(d);
}

TEST(File, NeverOverwritesAnInput) {
  const fs::path d = fresh_dir("input");
  const fs::path in = d / "art.svg";
  std::ofstream(in) << "<svg/>";
  fs::create_symlink(in, d / "alias.svg");
  for (const std::string& target : std::vector<std::string>{in.string(), (d / "alias.svg").string(), (d / "." / "art.svg").string()}) {
    auto r = write_file_atomic(target, "oops", {in.string()});
    ASSERT_FALSE(r) << target;
    EXPECT_EQ(r.error().kind, ErrorKind::Io);
  }
  EXPECT_EQ(slurp(in), "<svg/>");
  fs::remove_all(d);
}

TEST(File, ReportsUnwritableLocations) {
  auto r = write_file_atomic("/nonexistent-dir-kerf/x.json", "x");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::Io);
}

// A set of outputs: nothing is replaced until commit, everything is after it, and a failure or
// an uncommitted set leaves the old files and no temporaries.
TEST(File, OutputSetsAreReplacedTogetherOrNotAtAll) {
  const fs::path d = fresh_dir("set");
  const std::string a = (d / "a.json").string(), b = (d / "b.svg").string();
  std::ofstream(a) << "old a";
  std::ofstream(b) << "old b";
  auto files = [&] { return std::distance(fs::directory_iterator(d), fs::directory_iterator{}); };
  {
    OutputFiles out;
    ASSERT_TRUE(out.add(a, "new a"));
    EXPECT_EQ(slurp(a), "old a");  // written aside, not yet in place
    EXPECT_EQ(files(), 3);
  }  // destroyed uncommitted
  EXPECT_EQ(slurp(a), "old a");
  EXPECT_EQ(files(), 2);
  {
    const fs::path in = d / "art.svg";
    std::ofstream(in) << "<svg/>";
    OutputFiles out({in.string()});
    ASSERT_TRUE(out.add(a, "new a"));
    EXPECT_FALSE(out.add(in.string(), "oops"));  // an input: refused, and the set fails
    EXPECT_FALSE(out.add(b, "new b"));
    EXPECT_FALSE(out.commit());
    EXPECT_EQ(slurp(in), "<svg/>");
    fs::remove(in);
  }
  EXPECT_EQ(slurp(a), "old a");
  EXPECT_EQ(slurp(b), "old b");
  EXPECT_EQ(files(), 2);
  {
    OutputFiles out;
    ASSERT_TRUE(out.add(a, "new a"));
    ASSERT_TRUE(out.add(b, "new b"));
    ASSERT_TRUE(out.commit());
  }
  EXPECT_EQ(slurp(a), "new a");
  EXPECT_EQ(slurp(b), "new b");
  EXPECT_EQ(files(), 2);
  {
    OutputFiles out;
    ASSERT_TRUE(out.add(a, "newer a"));
    EXPECT_FALSE(out.add((d / "no-such-dir" / "c.svg").string(), "c"));  // unwritable: the set fails
    EXPECT_FALSE(out.commit());
  }
  EXPECT_EQ(slurp(a), "new a");
  EXPECT_EQ(files(), 2);
  fs::remove_all(d);
}

// An output rendered into its temporary as it goes; a renderer that throws fails the set and
// leaves nothing behind.
TEST(File, OutputsRenderedInPiecesAndRenderersThatThrow) {
  const fs::path d = fresh_dir("render");
  const std::string a = (d / "a.svg").string(), b = (d / "b.svg").string();
  {
    OutputFiles out;
    ASSERT_TRUE(out.add(a, [](const TextSink& sink) {
      for (int i = 0; i < 1000; ++i) sink("line " + std::to_string(i) + "\n");
    }));
    ASSERT_TRUE(out.commit());
  }
  std::string expected;
  for (int i = 0; i < 1000; ++i) expected += "line " + std::to_string(i) + "\n";
  EXPECT_EQ(slurp(a), expected);
  {
    OutputFiles out;
    ASSERT_TRUE(out.add(b, "b"));
    EXPECT_THROW((void)out.add(a, [](const TextSink& sink) {
      sink("partial");
      throw std::bad_alloc();
    }), std::bad_alloc);
    EXPECT_FALSE(out.commit());
  }
  EXPECT_EQ(slurp(a), expected);
  EXPECT_FALSE(fs::exists(b));
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
  fs::remove_all(d);
}

}  // namespace
}  // namespace kerf
