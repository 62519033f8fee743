// The Markdown table and JSON shapes of `come eval`'s report.
#include <gtest/gtest.h>

#include "eval/report_json.hpp"
#include "eval/report_table.hpp"

namespace ev = come::eval;

namespace {
ev::T2mRow row(const std::string& name, double base, bool withMm) {
    ev::T2mRow r;
    r.name = name;
    r.top1 = {base, 0.003};
    r.top2 = {base + 0.1, 0.002};
    r.top3 = {base + 0.2, 0.0021};
    r.fid = {0.0024, 0.0001};
    r.mmDist = {2.974, 0.008};
    r.diversity = {9.503, 0.065};
    if (withMm) r.mmodality = ev::MeanCi{1.704, 0.061};
    return r;
}
}  // namespace

TEST(ReportTable, ExactT2mTable) {
    const std::string md =
        ev::toMarkdown(ev::t2mTable({row("Real motion", 0.511, false), row("COME", 0.5, true)}));
    const std::string expected =
        "| Methods | R-Precision Top 1 ↑ | Top 2 ↑ | Top 3 ↑ | FID ↓ | MM-Dist ↓ | Diversity → | "
        "MModality ↑ |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- |\n"
        "| Real motion | 0.511±0.003 | 0.611±0.002 | 0.711±0.002 | 0.002±0.000 | 2.974±0.008 | "
        "9.503±0.065 | - |\n"
        "| COME | 0.500±0.003 | 0.600±0.002 | 0.700±0.002 | 0.002±0.000 | 2.974±0.008 | "
        "9.503±0.065 | 1.704±0.061 |\n";
    EXPECT_EQ(md, expected);
}

TEST(ReportTable, EscapesAndValidates) {
    ev::MarkdownTable t{{"a", "b"}, {{"x|y", "1"}}};
    EXPECT_EQ(ev::toMarkdown(t), "| a | b |\n| --- | --- |\n| x\\|y | 1 |\n");
    t.rows.push_back({"only one"});
    EXPECT_THROW(ev::toMarkdown(t), std::invalid_argument);
    EXPECT_EQ(ev::formatNumber(-0.0001), "0.000");
    EXPECT_EQ(ev::formatNumber(std::nan("")), "nan");
}

TEST(ReportJson, Structure) {
    const auto j = ev::t2mReportJson(row("Real motion", 0.511, false), row("COME", 0.5, true));
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j.size(), 2u);
    for (const char* r : {"ground_truth", "model"}) {
        ASSERT_TRUE(j.contains(r));
        EXPECT_EQ(j[r].size(), 7u);
        for (const char* m : {"fid", "r_precision_top1", "r_precision_top2", "r_precision_top3",
                              "mm_dist", "diversity", "mmodality"}) {
            ASSERT_TRUE(j[r].contains(m)) << r << "." << m;
            EXPECT_TRUE(j[r][m].contains("mean"));
            EXPECT_TRUE(j[r][m].contains("ci95"));
        }
    }
    EXPECT_DOUBLE_EQ(j["model"]["r_precision_top1"]["mean"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(j["model"]["mmodality"]["ci95"].get<double>(), 0.061);
    EXPECT_TRUE(j["ground_truth"]["mmodality"]["mean"].is_null());
}
