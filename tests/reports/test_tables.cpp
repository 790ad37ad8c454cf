#include <gtest/gtest.h>

#include "reports/report_parts.hpp"

using namespace roughgas::reports;

TEST(LatexCell, ValueWithUncertaintyBecomesNum) {
  EXPECT_EQ(latex_cell("1.92(6)"), "\\num{1.92(6)}");
  EXPECT_EQ(latex_cell("12.3(1.5)"), "\\num{12.3(1.5)}");
  EXPECT_EQ(latex_cell("-0.0(4)"), "\\num{-0.0(4)}");
  EXPECT_EQ(latex_cell("12300(600)"), "\\num{12300(600)}");
  EXPECT_EQ(latex_cell("3.25"), "\\num{3.25}");
}

TEST(LatexCell, TextIsEscaped) {
  EXPECT_EQ(latex_cell("3.2 (error unavailable)"), "\\num{3.2} (error unavailable)");
  EXPECT_EQ(latex_cell("alpha_v & 50%"), "alpha\\_v \\& 50\\%");
}

TEST(MarkdownTable, EscapesPipes) {
  const Table t{{"a", "b"}, {{"x|y", "1(2)"}}};
  EXPECT_EQ(markdown_table(t), "| a | b |\n|---|---|\n| x\\|y | 1(2) |\n");
}

TEST(LatexTable, HasOneRowPerRow) {
  const Table t{{"key", "value"}, {{"R", "3.43(5)"}, {"T_rot", "56(1)"}}};
  const auto tex = latex_table(t, "caption");
  EXPECT_NE(tex.find("R & \\num{3.43(5)} \\\\"), std::string::npos);
  EXPECT_NE(tex.find("T\\_rot & \\num{56(1)} \\\\"), std::string::npos);
  EXPECT_NE(tex.find("\\begin{tabular}{ll}"), std::string::npos);
}

TEST(MeanField, PaperReferenceValues) {
  // docs/physics.md: R(r = 0.1, r_t = 1) = 3.4255; T_rot ratio at r = 0.9 is 1.2853.
  roughgas::Scene scene;
  scene.model.area_fraction = 0.34;
  scene.model.q = 0.4;
  scene.model.r = 0.1;
  scene.model.r_t = 1.0;
  scene.model.rotational = roughgas::engine::Driving{};
  scene.model.rotational->f_dr = 10.0;
  scene.model.rotational->T_dr = 10.0;
  const auto m = mean_field_steady(scene);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->R, 3.4255, 1e-4);
  EXPECT_NEAR(mean_field_steady(scene, 0.9)->T_rot / mean_field_steady(scene, 0.0)->T_rot, 1.2853,
              1e-4);
  EXPECT_FALSE(mean_field_steady(scene, std::nullopt, -1.0));
}
