// Class-balanced sampling: the weighted sampler draws by weight, resumes exactly and refuses a
// checkpoint drawn under other weights; group weights equalise contents.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "train/batch_sampler.hpp"
#include "train/class_balance.hpp"

using come::train::BalanceConfig;
using come::train::BatchSampler;

namespace {

std::vector<int64_t> histogram(const std::vector<int64_t>& draws, int64_t size) {
    std::vector<int64_t> h(static_cast<size_t>(size), 0);
    for (int64_t d : draws) ++h[static_cast<size_t>(d)];
    return h;
}

}  // namespace

TEST(WeightedBatchSampler, DrawsInProportionToTheWeights) {
    BatchSampler sampler(4, 5, {1.0, 0.0, 1.0, 8.0});
    const auto h = histogram(sampler.next(40000), 4);
    EXPECT_EQ(h[1], 0) << "a zero weight is never drawn";
    // Binomial standard deviation at p = 0.8, n = 40000 is 0.002: 0.01 is five of them.
    EXPECT_NEAR(double(h[3]) / 40000.0, 0.8, 0.01);
    EXPECT_NEAR(double(h[0]) / 40000.0, 0.1, 0.01);
    EXPECT_EQ(sampler.epoch(), 9999) << "an epoch is still datasetSize draws";
}

TEST(WeightedBatchSampler, ResumesExactlyAndRefusesOtherWeights) {
    const std::vector<double> w = {3.0, 1.0, 1.0, 0.5, 2.0};
    BatchSampler sampler(5, 7, w), copy(5, 7, w);
    sampler.next(8);
    const auto state = sampler.state();
    const auto expected = sampler.next(23);  // crosses epoch boundaries
    copy.setState(state, "test");
    EXPECT_EQ(copy.next(23), expected);

    BatchSampler otherWeights(5, 7, {3.0, 1.0, 1.0, 0.5, 2.5});
    EXPECT_THROW(otherWeights.setState(state, "run"), std::runtime_error);
    BatchSampler unweighted(5, 7);
    EXPECT_THROW(unweighted.setState(state, "run"), std::runtime_error);
    // A checkpoint written before weights existed has no fingerprint: it is unweighted.
    auto old = unweighted.state();
    old.erase("weights");
    EXPECT_NO_THROW(unweighted.setState(old, "run"));
    EXPECT_THROW(copy.setState(old, "run"), std::runtime_error);
}

TEST(WeightedBatchSampler, RefusesBadWeights) {
    EXPECT_THROW(BatchSampler(3, 1, {1.0, 2.0}), std::runtime_error);
    EXPECT_THROW(BatchSampler(2, 1, {1.0, -1.0}), std::runtime_error);
    EXPECT_THROW(BatchSampler(2, 1, {0.0, 0.0}), std::runtime_error);
    EXPECT_THROW(BatchSampler(2, 1, {1.0, std::nan("")}), std::runtime_error);
}

TEST(ClassBalance, EveryContentEquallyOftenAtPowerOne) {
    // The shape of the Bandai data: hundreds of hand raises, a handful of walks, one kick.
    std::vector<std::string> contents, styles;
    for (int i = 0; i < 400; ++i) contents.push_back("raise-up-both-hands");
    for (int i = 0; i < 20; ++i) contents.push_back("walk");
    contents.push_back("kick");
    for (size_t i = 0; i < contents.size(); ++i) styles.push_back(i % 2 ? "old" : "normal");

    BalanceConfig c;
    c.by = "content";
    c.power = 1.0;
    const auto w = come::train::balancedSampleWeights(c, contents, styles, "data");
    ASSERT_EQ(w.size(), contents.size());
    std::map<std::string, double> share;
    for (size_t i = 0; i < w.size(); ++i) share[contents[i]] += w[i];
    EXPECT_NEAR(share["kick"], share["walk"], 1e-9);
    EXPECT_NEAR(share["kick"], share["raise-up-both-hands"], 1e-9);

    c.power = 0.5;  // tempered: the kick gains, but less than a third of the draws
    const auto tempered = come::train::balancedSampleWeights(c, contents, styles, "data");
    double total = 0.0;
    for (double x : tempered) total += x;
    EXPECT_GT(tempered.back() / total, 1.0 / 421.0);
    EXPECT_LT(tempered.back() / total, 1.0 / 3.0);

    c.by = "content_style";
    c.power = 1.0;
    const auto byStyle = come::train::balancedSampleWeights(c, contents, styles, "data");
    EXPECT_DOUBLE_EQ(byStyle.back(), 1.0) << "the kick is alone in its content x style group";
    EXPECT_DOUBLE_EQ(byStyle.front(), 1.0 / 200.0);
    EXPECT_NE(come::train::balanceReport(c, contents, styles, byStyle).find("kick / normal"),
              std::string::npos);

    c.by = "none";
    EXPECT_TRUE(come::train::balancedSampleWeights(c, contents, styles, "data").empty());
}

TEST(ClassBalance, ConfigurationAndLabelErrorsNameTheField) {
    const auto message = [](const nlohmann::json& j) {
        try {
            BalanceConfig::fromJson(j, "stage.json");
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message({{"by", "colour"}}).find("stage.json: balance.by"), std::string::npos);
    EXPECT_NE(message({{"power", 2.0}}).find("balance.power"), std::string::npos);
    EXPECT_NE(message({{"powr", 1.0}}).find("unknown field 'powr'"), std::string::npos);
    EXPECT_NE(message(nlohmann::json::array()).find("not an object"), std::string::npos);
    const auto ok = BalanceConfig::fromJson({{"by", "content_style"}, {"power", 0.5}}, "s");
    EXPECT_EQ(ok.by, "content_style");
    EXPECT_EQ(ok.power, 0.5);

    BalanceConfig c;
    c.by = "content";
    try {
        come::train::balancedSampleWeights(c, {"walk", ""}, {"old", "old"}, "DATASET");
        FAIL() << "a clip without a label was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("DATASET"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("labels.tsv"), std::string::npos);
    }
}
