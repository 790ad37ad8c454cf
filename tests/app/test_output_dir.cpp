// Sweep point folders named by their values, and --replace recognising them.
#include "app/output_dir.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace roughgas::app {
namespace {

using Points = std::vector<std::vector<std::string>>;

TEST(PointDirectories, AreTheValuesWithTheLastPartOfEachKey) {
  EXPECT_EQ(point_directories({{"collision.r=0.1"}, {"collision.r=0.5"}}),
            (std::vector<std::string>{"r=0.1", "r=0.5"}));
  EXPECT_EQ(point_directories({{"driving.rotational.f_dr=10", "driving.rotational.T_dr=10"},
                               {"collision.r=-0.8", "collision.tc=1e-5"}}),
            (std::vector<std::string>{"f_dr=10,T_dr=10", "r=-0.8,tc=1e-5"}));
}

TEST(PointDirectories, KeepWholeKeysWhereTwoShareTheirLastPart) {
  EXPECT_EQ(point_directories({{"driving.rotational.f_dr=1", "driving.translational.f_dr=2"}}),
            (std::vector<std::string>{"driving.rotational.f_dr=1,driving.translational.f_dr=2"}));
}

TEST(PointDirectories, NeverLeaveTheFolderAndNeverRepeat) {
  const auto names =
      point_directories({{"run.seed=../../etc"}, {"run.seed=.._.._etc"}, {"system.N=a b/c"}});
  ASSERT_EQ(names.size(), 3u);
  EXPECT_EQ(names[0], "seed=.._.._etc");
  EXPECT_EQ(names[1], "seed=.._.._etc-1");
  EXPECT_EQ(names[2], "N=a_b_c");
  for (const auto& n : names) EXPECT_EQ(n.find('/'), std::string::npos) << n;
}

TEST(PointDirectories, AreRemovedByReplaceAsFoldersOnly) {
  EXPECT_TRUE(roughgas_entry("r=0.1", false, true));
  EXPECT_FALSE(roughgas_entry("notes=mine.txt", false, false));
  EXPECT_TRUE(roughgas_entry("point-3", false, true));
}

}  // namespace
}  // namespace roughgas::app
