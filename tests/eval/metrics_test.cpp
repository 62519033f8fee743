// Metrics on hand-checkable inputs: FID (self, closed forms), R-precision (matched, shuffled),
// MM-Dist, diversity, MModality, the confidence interval, clustering indices, retrieval, MPJPE.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eval/clustering.hpp"
#include "eval/diversity.hpp"
#include "eval/fid.hpp"
#include "eval/foot_skating.hpp"
#include "eval/matching.hpp"
#include "eval/mpjpe.hpp"
#include "eval/retrieval_metrics.hpp"
#include "eval/statistics.hpp"

namespace ev = come::eval;

namespace {
torch::Tensor randn(int64_t n, int64_t d, uint64_t seed) {
    auto g = torch::make_generator<at::CPUGeneratorImpl>(seed);
    return torch::randn({n, d}, g, torch::kFloat64);
}
}  // namespace

TEST(Fid, SetAgainstItselfIsZero) {
    const torch::Tensor x = randn(500, 16, 1);
    EXPECT_NEAR(ev::fid(x, x), 0.0, 1e-6);
    const torch::Tensor y = randn(40, 64, 2);  // rank-deficient covariance (N < D)
    EXPECT_NEAR(ev::fid(y, y), 0.0, 1e-6);
}

TEST(Fid, DiagonalGaussiansMatchClosedForm) {
    ev::GaussianStats a{torch::tensor({0.0, 1.0, 2.0}, torch::kFloat64),
                        torch::diag(torch::tensor({1.0, 4.0, 9.0}, torch::kFloat64))};
    ev::GaussianStats b{torch::tensor({1.0, 1.0, 0.0}, torch::kFloat64),
                        torch::diag(torch::tensor({4.0, 1.0, 1.0}, torch::kFloat64))};
    // |dm|^2 = 1 + 0 + 4; per axis (s1 + s2 - 2 sqrt(s1 s2)) = (sqrt s1 - sqrt s2)^2 = 1 + 1 + 4
    EXPECT_NEAR(ev::frechetDistance(a, b), 11.0, 1e-9);
}

TEST(Fid, NonCommutingCovariancesMatchTwoByTwoFormula) {
    const torch::Tensor s1 = torch::tensor({{2.0, 0.7}, {0.7, 1.0}}, torch::kFloat64);
    const torch::Tensor s2 = torch::tensor({{1.5, -0.4}, {-0.4, 3.0}}, torch::kFloat64);
    ev::GaussianStats a{torch::tensor({0.5, -1.0}, torch::kFloat64), s1};
    ev::GaussianStats b{torch::tensor({0.0, 2.0}, torch::kFloat64), s2};
    // For a 2x2 M with positive eigenvalues, tr sqrt(M) = sqrt(tr M + 2 sqrt(det M)).
    const torch::Tensor m = s1.matmul(s2);
    const double trSqrt =
        std::sqrt(m.trace().item<double>() + 2.0 * std::sqrt(torch::det(m).item<double>()));
    const double expected =
        0.25 + 9.0 + s1.trace().item<double>() + s2.trace().item<double>() - 2.0 * trSqrt;
    EXPECT_NEAR(ev::frechetDistance(a, b), expected, 1e-9);
}

TEST(Fid, SampledGaussiansApproachClosedForm) {
    const torch::Tensor x = randn(20000, 4, 3);
    const torch::Tensor y = randn(20000, 4, 4) * 2.0 + 1.0;
    // N(0, I) vs N(1, 4I): 4 * 1 + 4 * (1 + 4 - 2 * 2) = 8
    EXPECT_NEAR(ev::fid(x, y), 8.0, 0.25);
}

TEST(Fid, RejectsBadInput) {
    EXPECT_THROW(ev::fid(randn(1, 3, 1), randn(5, 3, 2)), std::invalid_argument);
    EXPECT_THROW(ev::fid(randn(5, 3, 1), randn(5, 4, 2)), std::invalid_argument);
    torch::Tensor bad = randn(5, 3, 1);
    bad[0][0] = std::nan("");
    EXPECT_THROW(ev::fid(bad, bad), std::invalid_argument);
}

TEST(RPrecision, PerfectlyMatchedIsOne) {
    const torch::Tensor x = randn(96, 8, 5);
    const auto r = ev::rPrecision(x, x);
    EXPECT_EQ(r.batches, 3);
    for (double v : r.topK) EXPECT_DOUBLE_EQ(v, 1.0);
    EXPECT_NEAR(ev::mmDist(x, x), 0.0, 1e-12);
}

TEST(RPrecision, ShuffledIsNearChance) {
    const int64_t n = 32 * 400;
    const torch::Tensor motion = randn(n, 8, 6);
    const torch::Tensor text = randn(n, 8, 7);  // unrelated to the motions
    const auto r = ev::rPrecision(motion, text);
    // binomial std of the top-3 rate over 12800 draws is about 0.0024
    EXPECT_NEAR(r.topK[0], 1.0 / 32.0, 0.01);
    EXPECT_NEAR(r.topK[1], 2.0 / 32.0, 0.012);
    EXPECT_NEAR(r.topK[2], 3.0 / 32.0, 0.015);
}

TEST(RPrecision, CountsRanksWithinBatchAndDropsIncompleteBatch) {
    // 33 rows: only the first 32 count. Motion 0's caption is pushed to rank 2.
    torch::Tensor text = torch::arange(33, torch::kFloat64).unsqueeze(1) * 10.0;
    torch::Tensor motion = text.clone();
    motion[0][0] = 6.0;  // caption 0 at distance 6, caption 1 at 4: rank 2
    const auto r = ev::rPrecision(motion, text);
    EXPECT_EQ(r.batches, 1);
    EXPECT_DOUBLE_EQ(r.topK[0], 31.0 / 32.0);
    EXPECT_DOUBLE_EQ(r.topK[1], 1.0);
    // Each row's own rank (0-based); the dropped row has none.
    ASSERT_EQ(r.rank.size(), 33u);
    EXPECT_EQ(r.rank[0], 1);
    for (int i = 1; i < 32; ++i) EXPECT_EQ(r.rank[size_t(i)], 0) << i;
    EXPECT_EQ(r.rank[32], -1);
    EXPECT_NEAR(ev::mmDist(motion.narrow(0, 0, 2), text.narrow(0, 0, 2)), 3.0, 1e-12);
    EXPECT_THROW(ev::rPrecision(motion.narrow(0, 0, 31), text.narrow(0, 0, 31)),
                 std::invalid_argument);
}

TEST(Diversity, IdenticalMotionsAreZeroAndKnownSpread) {
    const torch::Tensor same = torch::ones({400, 5}, torch::kFloat64);
    EXPECT_DOUBLE_EQ(ev::diversity(same, 300, 1), 0.0);
    // Two points 3 apart, many copies: a random pair is 3 apart with probability ~1/2.
    torch::Tensor two = torch::zeros({1000, 1}, torch::kFloat64);
    two.narrow(0, 500, 500).fill_(3.0);
    EXPECT_NEAR(ev::diversity(two, 300, 7), 1.5, 0.3);
    EXPECT_EQ(ev::diversity(two, 300, 7), ev::diversity(two, 300, 7));  // seeded
}

TEST(MModality, IdenticalSamplesAreZeroDistinctPairsExact) {
    EXPECT_DOUBLE_EQ(ev::mmodality(torch::ones({4, 10, 3}, torch::kFloat64), 10, 1), 0.0);
    // two samples per caption, 2 apart: every distinct pair is exactly 2
    torch::Tensor x = torch::zeros({3, 2, 1}, torch::kFloat64);
    x.select(1, 1).fill_(2.0);
    EXPECT_DOUBLE_EQ(ev::mmodality(x, 10, 3), 2.0);
    EXPECT_THROW(ev::mmodality(torch::zeros({3, 1, 2}), 10, 1), std::invalid_argument);
}

TEST(Statistics, ConfidenceIntervalUsesPopulationStd) {
    // values 1..4: mean 2.5, population std sqrt(1.25); ci = 1.96 * sqrt(1.25) / 2
    const auto r = ev::meanCi({1.0, 2.0, 3.0, 4.0});
    EXPECT_DOUBLE_EQ(r.mean, 2.5);
    EXPECT_NEAR(r.ci95, 1.96 * std::sqrt(1.25) / 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(ev::meanCi({7.0}).ci95, 0.0);
    EXPECT_THROW(ev::meanCi({}), std::invalid_argument);
}

TEST(Clustering, HandCheckedIndices) {
    // class 0 at x = 0, 2; class 1 at x = 10, 12 (1-D)
    const torch::Tensor x = torch::tensor({{0.0}, {2.0}, {10.0}, {12.0}}, torch::kFloat64);
    const std::vector<int64_t> labels = {4, 4, 9, 9};
    // sample 0: a = 2, b = (10 + 12) / 2 = 11 -> 9/11; sample 1: a = 2, b = 9 -> 7/9; symmetric
    EXPECT_NEAR(ev::silhouetteScore(x, labels), (9.0 / 11.0 + 7.0 / 9.0) / 2.0, 1e-12);
    // centroids 1, 11, mean 6: B = 2*25 + 2*25 = 100, W = 4; CH = (100 / 1) / (4 / 2) = 50
    EXPECT_NEAR(ev::calinskiHarabasz(x, labels), 50.0, 1e-12);
    // s = 1 each, centroid distance 10: DB = 0.2
    EXPECT_NEAR(ev::daviesBouldin(x, labels), 0.2, 1e-12);
    EXPECT_DOUBLE_EQ(ev::knnAccuracy(x, labels, 1), 1.0);
    // k = 3: each sample's neighbours are 1 own + 2 others -> always wrong
    EXPECT_DOUBLE_EQ(ev::knnAccuracy(x, labels, 3), 0.0);
    EXPECT_THROW(ev::silhouetteScore(x, {1, 1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(ev::knnAccuracy(x, labels, 4), std::invalid_argument);
}

TEST(Retrieval, RanksAndMedian) {
    // query i's own item at rank i + 1 for a permuted distance matrix
    const int64_t n = 10;
    torch::Tensor d = torch::zeros({n, n}, torch::kFloat64);
    for (int64_t i = 0; i < n; ++i)
        for (int64_t j = 0; j < n; ++j)
            d[i][j] = static_cast<double>(j == i ? i : (j < i ? j : j + 100));
    // row i: items j < i have distance j < i (closer), so own rank = i + 1
    const auto s = ev::retrievalScores(d);
    EXPECT_DOUBLE_EQ(s.recall[0], 0.1);
    EXPECT_DOUBLE_EQ(s.recall[2], 0.3);
    EXPECT_DOUBLE_EQ(s.recall[4], 1.0);
    EXPECT_DOUBLE_EQ(s.medianRank, 5.5);
}

TEST(Mpjpe, Millimetres) {
    come::JointClip a(2), b(2);
    for (auto& p : b.positions) p = glm::vec3(0.003f, 0.004f, 0.0f);  // 5 mm everywhere
    // A uniform offset is root motion only: all global error, no pose error.
    EXPECT_NEAR(ev::globalMpjpeMillimetres(a, b), 5.0, 1e-4);
    EXPECT_NEAR(ev::mpjpeMillimetres(a, b), 0.0, 1e-6);
    // One joint 22 mm off in frame 1 of 2 (the pelvis stays): pose error 22 / 44 joint positions.
    come::JointClip c = a;
    c.at(1, 15) = glm::vec3(0.0f, 0.022f, 0.0f);
    EXPECT_NEAR(ev::mpjpeMillimetres(a, c), 0.5, 1e-4);
    EXPECT_NEAR(ev::globalMpjpeMillimetres(a, c), 0.5, 1e-4);
    // Moving the pelvis alone moves every other joint relative to it.
    come::JointClip d = a;
    d.at(0, 0) = glm::vec3(0.044f, 0.0f, 0.0f);
    EXPECT_NEAR(ev::globalMpjpeMillimetres(a, d), 1.0, 1e-4);
    EXPECT_NEAR(ev::mpjpeMillimetres(a, d), 21.0, 1e-3);
    // The pelvis path error counts frames, not joints: 44 mm in frame 0 of 2.
    ev::MpjpeAccumulator acc;
    acc.add(a, d);
    acc.add(a, c);
    EXPECT_NEAR(acc.pelvisMean(), 44.0 / 4.0, 1e-4);
    EXPECT_THROW(ev::mpjpeMillimetres(a, come::JointClip(3)), std::invalid_argument);
    EXPECT_THROW(ev::MpjpeAccumulator().pelvisMean(), std::invalid_argument);
}

TEST(FootSkating, CountsPlantedFeetThatSlide) {
    // 4 frames, 3 frame pairs. The left toe is planted (2 cm high) and slides 3 cm in the second
    // pair only; the right toe slides 10 cm every pair but is lifted (20 cm) in the third.
    come::JointClip clip(4);
    const float leftX[] = {0.0f, 0.01f, 0.04f, 0.05f};
    for (int f = 0; f < 4; ++f) {
        clip.at(f, come::kLeftFoot) = glm::vec3(leftX[f], 0.02f, 0.0f);
        clip.at(f, come::kRightFoot) = glm::vec3(0.0f, f >= 2 ? 0.2f : 0.01f, 0.1f * float(f));
    }
    // Pair 0: right toe slides 10 cm on the floor. Pair 1: left slides 3 cm; the right toe
    // lifts off in frame 2 (not both frames on the floor). Pair 2: neither.
    const ev::SkateCount count = ev::footSkating(clip);
    EXPECT_EQ(count.pairs, 3);
    EXPECT_EQ(count.skating, 2);
    EXPECT_NEAR(count.ratio(), 2.0 / 3.0, 1e-12);
    EXPECT_EQ(ev::footSkating(come::JointClip(1)).pairs, 0);
    EXPECT_EQ(ev::SkateCount{}.ratio(), 0.0);
}
