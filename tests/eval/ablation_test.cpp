// The ablation studies' plumbing: every Table 4 / Table 5 row is a valid stage configuration that
// differs from the base exactly where the row says; row selection; the sampler-study table and
// chart series; the line chart draws each series where its values are.
#include <gtest/gtest.h>

#include "come/skeleton/line_chart.hpp"
#include "eval/ablation_rows.hpp"
#include "eval/ablation_study.hpp"
#include "eval/generation_study.hpp"
#include "train/stages/ccdit_stage.hpp"
#include "train/stages/mocmae_stage.hpp"

namespace ev = come::eval;

namespace {

// The model fields where `a` and `b` differ.
std::vector<std::string> differingFields(const nlohmann::json& a, const nlohmann::json& b) {
    std::vector<std::string> out;
    for (const auto& [key, value] : a.items())
        if (!b.contains(key) || b.at(key) != value) out.push_back(key);
    return out;
}

template <typename Config>
void checkRows(const std::vector<ev::AblationRow>& rows, const nlohmann::json& base) {
    const Config reference = Config::fromJson(base, "base");
    for (const auto& row : rows) {
        SCOPED_TRACE(row.id);
        const Config c = Config::fromJson(ev::rowConfig(base, row), "row " + row.id);
        const auto changed =
            differingFields(c.toJson().at("model"), reference.toJson().at("model"));
        std::vector<std::string> patched;
        for (const auto& [key, value] : row.modelPatch.items()) patched.push_back(key);
        EXPECT_EQ(changed, patched);
        // Budget and seed are the base's for every row.
        EXPECT_EQ(c.toJson().at("train"), reference.toJson().at("train"));
    }
}

}  // namespace

TEST(AblationRows, EveryRowIsAValidConfigChangingOnlyItsSwitch) {
    const nlohmann::json base = {{"base", "tiny"}, {"train", {{"steps", 7}, {"seed", 3}}}};
    checkRows<come::stages::MocmaeStageConfig>(ev::mocmaeAblationRows(), base);
    checkRows<come::stages::CcditStageConfig>(ev::ccditAblationRows(), base);
    EXPECT_EQ(ev::mocmaeAblationRows().front().id, "full");
    EXPECT_EQ(ev::ccditAblationRows().front().id, "full");
    // The base's own model overrides stay under a row's patch.
    const nlohmann::json withWidth = {{"base", "tiny"}, {"model", {{"width", 48}}}};
    const auto j = ev::rowConfig(withWidth, ev::selectRows(ev::ccditAblationRows(), "dit")[0]);
    EXPECT_EQ(j.at("model").at("width"), 48);
    EXPECT_EQ(j.at("model").at("blockType"), "dit");
    EXPECT_THROW(ev::rowConfig(nlohmann::json::array(), ev::ccditAblationRows()[0]),
                 std::invalid_argument);
}

TEST(AblationRows, SelectionKeepsTheStudyOrderAndNamesUnknownRows) {
    const auto& all = ev::ccditAblationRows();
    EXPECT_EQ(ev::selectRows(all, "all").size(), all.size());
    EXPECT_EQ(ev::selectRows(all, "").size(), all.size());
    const auto some = ev::selectRows(all, "dit,full,no_word");
    ASSERT_EQ(some.size(), 3u);
    EXPECT_EQ(some[0].id, "full");
    EXPECT_EQ(some[1].id, "no_word");
    EXPECT_EQ(some[2].id, "dit");
    try {
        ev::selectRows(all, "full,no_such_row");
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("no_such_row"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("no_skip"), std::string::npos);
    }
    EXPECT_THROW(ev::selectRows(all, ","), std::invalid_argument);
    // The w/o CFG row samples without guidance.
    EXPECT_EQ(ev::selectRows(all, "no_cfg")[0].guidanceScale, 1.0f);
    EXPECT_LT(ev::selectRows(all, "full")[0].guidanceScale, 0.0f);
}

TEST(GenerationStudy, TableAndSeriesPerSampler) {
    std::vector<ev::StudyResult> results;
    for (auto sampler : {come::SamplerChoice::kDdim, come::SamplerChoice::kDpmppSde})
        for (int steps : {20, 5, 10}) {
            ev::StudyResult r;
            r.point = {sampler, steps, 2.5f};
            r.row.fid = {1.0 / steps + (sampler == come::SamplerChoice::kDdim ? 0.1 : 0.0), 0.01};
            r.row.top3 = {0.5 + 0.01 * steps, 0.0};
            r.secondsPerClip = 0.001 * steps;
            results.push_back(r);
        }
    const auto table = ev::studyTable(results);
    ASSERT_EQ(table.rows.size(), 6u);
    EXPECT_EQ(table.rows[0][0], "ddim");
    EXPECT_EQ(table.rows[0][1], "20");
    EXPECT_EQ(table.rows[0][3], "0.150±0.010");
    EXPECT_EQ(table.rows[0][8], "-");  // no latency measured

    const auto series = ev::studySeries(results, false, "fid");
    ASSERT_EQ(series.size(), 2u);
    EXPECT_EQ(series[0].label, "ddim");
    ASSERT_EQ(series[1].points.size(), 3u);
    EXPECT_EQ(series[1].points[0].first, 5.0);  // sorted by steps
    EXPECT_DOUBLE_EQ(series[1].points[0].second, 0.2);
    const auto byCfg = ev::studySeries(results, true, "top3");
    EXPECT_EQ(byCfg.size(), 6u);  // one (sampler, steps) series each, x = CFG
    EXPECT_THROW(ev::studySeries(results, false, "mpjpe"), std::invalid_argument);
}

TEST(LineChart, DrawsEachSeriesWhereItsValuesAre) {
    // A rising blue line and a falling red one: blue is high (small y) on the right, red on the
    // left.
    come::ChartSeries up{"up", {{0, 0}, {10, 10}}, false};
    come::ChartSeries down{"down", {{0, 10}, {10, 0}}, true};
    come::ChartOptions options;
    options.title = "test";
    const come::Image image = come::lineChart({up, down}, options);
    auto rowOf = [&](int x, come::Rgb c) {
        for (int y = 45; y < image.height() - 60; ++y) {
            const come::Rgb p = image.pixel(x, y);
            if (p.r == c.r && p.g == c.g && p.b == c.b) return y;
        }
        return -1;
    };
    const int blueLeft = rowOf(120, come::colors::kBlue),
              blueRight = rowOf(700, come::colors::kBlue);
    const int redLeft = rowOf(120, come::colors::kRed), redRight = rowOf(700, come::colors::kRed);
    ASSERT_GT(blueLeft, 0);
    ASSERT_GT(blueRight, 0);
    ASSERT_GT(redLeft, 0);
    ASSERT_GT(redRight, 0);
    EXPECT_GT(blueLeft, blueRight);
    EXPECT_LT(redLeft, redRight);
    options.logY = true;  // 0 is not drawable on a log axis, the rest still is
    EXPECT_NO_THROW(come::lineChart({up, down}, options));
    EXPECT_THROW(come::lineChart({{"empty", {}, false}}, options), std::runtime_error);
    options.width = 60;
    EXPECT_THROW(come::lineChart({up}, options), std::runtime_error);
}
