#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "support/shared_dir.hpp"
#include "train/loss_plot.hpp"
#include "train/training_log.hpp"

using namespace come::train;

namespace {

LogRecord record(int64_t step, double loss, bool withVal) {
    LogRecord r;
    r.step = step;
    r.lr = 1e-4 * step;
    r.train = {{"loss", loss}, {"rec", loss / 2}};
    if (withVal) r.val = {{"loss", loss * 1.1}};
    r.gradNorm = 0.5;
    r.clipsPerSecond = 120.0;
    r.elapsedSeconds = 0.25 * step;
    return r;
}

}  // namespace

TEST(TrainingLog, JsonLinesParseBack) {
    const auto dir = come::test::scratchDir("training_log");
    {
        TrainingLog log(dir / "log.jsonl", -1);
        for (int64_t s = 1; s <= 5; ++s) log.append(record(s, 1.0 / s, s == 5));
        auto nan = record(6, std::nan(""), false);
        log.append(nan);  // a diverged loss is written as null, read back as NaN
    }
    const auto back = readTrainingLog(dir / "log.jsonl");
    ASSERT_EQ(back.size(), 6u);
    EXPECT_EQ(back[2].step, 3);
    EXPECT_DOUBLE_EQ(back[2].train.at("loss"), 1.0 / 3);
    EXPECT_DOUBLE_EQ(back[2].lr, 3e-4);
    EXPECT_TRUE(back[2].val.empty());
    EXPECT_DOUBLE_EQ(back[4].val.at("loss"), 0.2 * 1.1);
    EXPECT_DOUBLE_EQ(back[4].clipsPerSecond, 120.0);
    EXPECT_TRUE(std::isnan(back[5].train.at("loss")));
    // Each line is a standalone JSON object with the documented keys.
    std::ifstream in(dir / "log.jsonl");
    std::string first;
    std::getline(in, first);
    const auto j = nlohmann::json::parse(first);
    for (const char* key : {"step", "lr", "train", "grad_norm", "clips_per_s", "elapsed_s"})
        EXPECT_TRUE(j.contains(key)) << key;
}

TEST(TrainingLog, ResumeDropsLinesPastTheCheckpointAndACutLine) {
    const auto dir = come::test::scratchDir("training_log_resume");
    {
        TrainingLog log(dir / "log.jsonl", -1);
        for (int64_t s = 1; s <= 8; ++s) log.append(record(s, 1.0, false));
    }
    { std::ofstream(dir / "log.jsonl", std::ios::app) << R"({"step":9,"lr":0.1,"tra)"; }
    EXPECT_EQ(readTrainingLog(dir / "log.jsonl").size(), 8u);  // the cut line is ignored
    TrainingLog resumed(dir / "log.jsonl", 5);
    EXPECT_EQ(resumed.records().size(), 5u);
    resumed.append(record(6, 2.0, false));
    const auto back = readTrainingLog(dir / "log.jsonl");
    ASSERT_EQ(back.size(), 6u);
    EXPECT_EQ(back.back().step, 6);
    EXPECT_DOUBLE_EQ(back.back().train.at("loss"), 2.0);
}

TEST(TrainingLog, MalformedLinesNameTheLine) {
    const auto dir = come::test::scratchDir("training_log_bad");
    std::ofstream(dir / "log.jsonl") << toJsonLine(record(1, 1.0, false)) << "\n"
                                     << R"({"step":"two","lr":1,"train":{}})"
                                     << "\n";
    try {
        readTrainingLog(dir / "log.jsonl");
        FAIL() << "accepted a bad step";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("log.jsonl:2"), std::string::npos) << e.what();
    }
    std::ofstream(dir / "log.jsonl")
        << R"({"step":1,"lr":1,"train":{"loss":"x"},"grad_norm":0,"clips_per_s":0,"elapsed_s":0})"
        << "\n";
    EXPECT_THROW(readTrainingLog(dir / "log.jsonl"), std::runtime_error);
}

namespace {

bool isColor(come::Rgb p, come::Rgb c) {
    return std::abs(p.r - c.r) < 40 && std::abs(p.g - c.g) < 40 && std::abs(p.b - c.b) < 40;
}

// The mean row of pixels of colour `c` in column x (or -1).
double meanRowOf(const come::Image& image, int x, come::Rgb c, int yFrom) {
    double sum = 0;
    int n = 0;
    for (int y = yFrom; y < image.height(); ++y)
        if (isColor(image.pixel(x, y), c)) sum += y, ++n;
    return n ? sum / n : -1.0;
}

}  // namespace

TEST(LossPlot, DrawsTheCurvesWhereTheLossesAre) {
    std::vector<LogRecord> records;
    for (int64_t s = 1; s <= 200; ++s) {
        LogRecord r;
        r.step = s;
        r.train = {{"loss", std::exp(-0.02 * s)}};  // 0.98 down to 0.018: almost two decades
        if (s % 50 == 0) r.val = {{"loss", 1.3 * std::exp(-0.02 * s)}};
        records.push_back(r);
    }
    PlotOptions options;
    options.logScale = true;
    const auto image = plotLosses(records, options);
    EXPECT_EQ(image.width(), 960);
    // The train curve (first palette colour) is present across the plot and falls from left to
    // right; on a log axis an exponential decay is a straight line, so the row is linear in x.
    const int below = 140;                                              // under the legend
    const double left = meanRowOf(image, 110, come::colors::kBlue, 0);  // no legend there
    const double mid = meanRowOf(image, 480, come::colors::kBlue, 0);
    const double right = meanRowOf(image, 900, come::colors::kBlue, below);
    ASSERT_GT(left, 0);
    ASSERT_GT(mid, 0);
    ASSERT_GT(right, 0);
    EXPECT_LT(left, mid);
    EXPECT_LT(mid, right);
    EXPECT_NEAR(mid, (left + right) / 2, 0.08 * (right - left));
    // The validation points (second colour) exist too.
    int red = 0;
    for (int y = below; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            red += isColor(image.pixel(x, y), come::colors::kRed);
    EXPECT_GT(red, 20);

    const auto dir = come::test::scratchDir("loss_plot");
    saveLossPlot(records, dir / "loss.png", options);
    const std::string png = come::readFileLimited(dir / "loss.png", 10 << 20);
    ASSERT_GT(png.size(), 1000u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    options.logScale = false;
    EXPECT_NO_THROW(plotLosses(records, options));
    EXPECT_THROW(plotLosses({}, options), std::runtime_error);
}
