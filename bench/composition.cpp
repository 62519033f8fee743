// Composition on the shipped model (runtime/motion_composition), measured:
//  - transitions: FlowMDM's Peak Jerk (PJ, the largest joint-averaged jerk in the transition
//    window) and Area Under the Jerk (AUJ) over 1.5 s around each seam of two-segment timelines,
//    against naive concatenation of the two prompts' separately generated clips and against
//    every window of real motion (a HumanML3D take); foot skating of the same clips;
//  - what each segment shows: the shipped evaluator's rank of the segment's prompt among one
//    caption per content (top 1 / top 3), against single-prompt clips of the segment's length;
//  - kept frames: continuation and in-betweening frames that differ from the given ones;
//  - time and peak memory of one 60 s timeline of six prompts.
//   bench_composition [--model DIR] [--evaluator DIR] [--real TAKE.npy] [--seeds 4] [--threads 2]
#include <sys/resource.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "bench_common.hpp"
#include "come/skeleton/captions.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/npy.hpp"
#include "eval/evaluator.hpp"
#include "eval/foot_skating.hpp"
#include "runtime/composition_request.hpp"
#include "runtime/generator.hpp"

namespace {

using namespace come;
namespace fs = std::filesystem;

constexpr int kSegmentFrames = 100;  // 5 s each
constexpr int kWindow = 30;          // 1.5 s centred on the seam

// Joint-averaged jerk (m/s^3) at frames [from, to), third differences at 20 fps.
std::vector<double> jerk(const JointClip& j, int from, int to) {
    std::vector<double> out;
    for (int f = std::max(from, 0); f + 3 <= std::min(to, j.frames - 1); ++f) {
        double sum = 0.0;
        for (int k = 0; k < kNumJoints; ++k)
            sum += glm::length(j.at(f + 3, k) - 3.0f * j.at(f + 2, k) + 3.0f * j.at(f + 1, k) -
                               j.at(f, k));
        out.push_back(sum / kNumJoints * kFps * kFps * kFps);
    }
    return out;
}

struct JerkTally {
    double peak = 0.0, area = 0.0;
    int windows = 0;
    void add(const std::vector<double>& curve) {
        double p = 0.0, a = 0.0;
        for (double v : curve) {
            p = std::max(p, v);
            a += v / kFps;
        }
        peak += p;
        area += a;
        ++windows;
    }
    double meanPeak() const { return peak / std::max(windows, 1); }
    double meanArea() const { return area / std::max(windows, 1); }
};

struct RankTally {
    int clips = 0, top1 = 0, top3 = 0;
    void add(int64_t rank) {
        ++clips;
        top1 += rank == 0;
        top3 += rank < 3;
    }
    double rate(int n) const { return static_cast<double>(n) / std::max(clips, 1); }
};

FeatureClip framesOf(const FeatureClip& clip, int from, int count) {
    FeatureClip out(count);
    std::copy(clip.frame(from), clip.frame(from) + static_cast<size_t>(count) * kFeatureDim,
              out.values.begin());
    return out;
}

long peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss / 1024;
}

}  // namespace

int main(int argc, char** argv) {
    const fs::path source = COME_SOURCE_DIR;
    const fs::path modelDir =
        bench::option(argc, argv, "model", (source / "assets/models/default").string());
    const fs::path evaluatorDir =
        bench::option(argc, argv, "evaluator", (source / "assets/evaluator").string());
    const char* shared = std::getenv("COME_SHARED_DIR");
    const fs::path realTake =
        bench::option(argc, argv, "real",
                      ((shared && *shared ? fs::path(shared) : source / "../shared") /
                       "data/humanml3d-reference/new_joint_vecs/012314.npy")
                          .string());
    const int seeds = bench::intListOption(argc, argv, "seeds", "4", 1, 100).front();
    torch::set_num_threads(bench::intListOption(argc, argv, "threads", "2", 1, 256).front());

    const auto generator = Generator::load(modelDir);
    c10::InferenceMode inference;
    const long loadedRss = peakRssMiB();

    // One 60 s timeline of six prompts.
    const CaptionTable table = readCaptionTable(source / "assets/captions/bandai.json");
    const std::vector<std::string> contents = {"walk", "run", "walk-turn-left",
                                               "bow",  "bye", "walk-back"};
    std::vector<std::string> prompts;
    for (const auto& c : contents) prompts.push_back(composeCaptions(table, c, "normal").at(0));
    CompositionRequest minute;
    minute.frames = 1200;
    for (size_t i = 0; i < prompts.size(); ++i)
        minute.segments.push_back({prompts[i], int(i) * 200, int(i + 1) * 200, std::nullopt});
    const double minuteSeconds = bench::seconds([&] { generator->compose(minute); });
    const long minuteRss = peakRssMiB();

    // Two-segment timelines, their naive concatenations and single clips.
    eval::TrainedEvaluator evaluator = eval::TrainedEvaluator::load(evaluatorDir);
    // Candidates: one normal caption of every content in the table (the study's prompts among
    // them), so a segment's rank is an R-precision over all the model's contents.
    std::vector<DatasetText> candidates;
    std::vector<size_t> candidateOf(prompts.size());  // prompts[i] is candidates[candidateOf[i]]
    for (const auto& entry : table.contents) {
        DatasetText text;
        text.caption = composeCaptions(table, entry.first, "normal").at(0);
        std::stringstream tags(posTags(table, text.caption));
        for (std::string t; tags >> t;) text.tokens.push_back(t);
        for (size_t i = 0; i < prompts.size(); ++i)
            if (prompts[i] == text.caption) candidateOf[i] = candidates.size();
        candidates.push_back(text);
    }
    std::vector<const DatasetText*> texts;
    for (const auto& t : candidates) texts.push_back(&t);
    const torch::Tensor textEmbeddings = evaluator.embedTexts(texts);
    const auto rankOf = [&](const FeatureClip& motion, size_t prompt) {
        const torch::Tensor m = evaluator.embedMotions({&motion});
        const torch::Tensor d = (textEmbeddings - m[0]).norm(2, 1);
        return (d < d[static_cast<int64_t>(candidateOf.at(prompt))]).sum().item<int64_t>();
    };

    JerkTally composedJerk, naiveJerk, realJerk;
    eval::SkateCount composedSkate, naiveSkate, singleSkate;
    RankTally composedRank, singleRank;
    int differingKept = 0, keptChecked = 0;
    for (int seed = 1; seed <= seeds; ++seed)
        for (size_t a = 0; a < prompts.size(); ++a) {
            const size_t b = (a + 1 + static_cast<size_t>(seed)) % prompts.size();
            if (a == b) continue;
            CompositionRequest r;
            r.frames = 2 * kSegmentFrames;
            r.segments = {{prompts[a], 0, kSegmentFrames, std::nullopt},
                          {prompts[b], kSegmentFrames, 2 * kSegmentFrames, std::nullopt}};
            r.seed = static_cast<uint64_t>(seed);
            const GeneratedClip composed = generator->compose(r);
            GenerationRequest single;
            single.prompts = {prompts[a], prompts[b]};
            single.seconds = kSegmentFrames / kFps;
            single.seed = static_cast<uint64_t>(seed);
            const auto clips = generator->generate(single);
            FeatureClip naive(2 * kSegmentFrames);
            std::copy(clips[0].features.values.begin(), clips[0].features.values.end(),
                      naive.values.begin());
            std::copy(clips[1].features.values.begin(), clips[1].features.values.end(),
                      naive.values.begin() + clips[0].features.values.size());
            const JointClip naiveJoints = jointsFromFeatures(naive);
            composedJerk.add(
                jerk(composed.joints, kSegmentFrames - kWindow / 2, kSegmentFrames + kWindow / 2));
            naiveJerk.add(
                jerk(naiveJoints, kSegmentFrames - kWindow / 2, kSegmentFrames + kWindow / 2));
            const eval::SkateCount cs = eval::footSkating(composed.joints);
            composedSkate.skating += cs.skating;
            composedSkate.pairs += cs.pairs;
            const eval::SkateCount ns = eval::footSkating(naiveJoints);
            naiveSkate.skating += ns.skating;
            naiveSkate.pairs += ns.pairs;
            for (const auto& c : clips) {
                const eval::SkateCount s = eval::footSkating(c.joints);
                singleSkate.skating += s.skating;
                singleSkate.pairs += s.pairs;
            }
            composedRank.add(rankOf(framesOf(composed.features, 0, kSegmentFrames), a));
            composedRank.add(
                rankOf(framesOf(composed.features, kSegmentFrames, kSegmentFrames), b));
            singleRank.add(rankOf(clips[0].features, a));
            singleRank.add(rankOf(clips[1].features, b));

            // Kept frames: the first clip continued by the second prompt.
            const GeneratedClip extended =
                generator->compose(continuationRequest(clips[0].features, prompts[b], 3.0f));
            for (int f = 0; f < kSegmentFrames; ++f, ++keptChecked)
                differingKept += !std::equal(clips[0].features.frame(f),
                                             clips[0].features.frame(f) + kFeatureDim,
                                             extended.features.frame(f));
        }
    if (fs::exists(realTake)) {
        const JointClip real = jointsFromFeatures(readFeatureClip(realTake));
        for (int f = 0; f + kWindow <= real.frames; f += 5)
            realJerk.add(jerk(real, f, f + kWindow));
    }

    std::printf("## Composition (%s, %d threads, %d seeds)\n\n", modelDir.filename().c_str(),
                torch::get_num_threads(), seeds);
    std::printf("| clips | PJ (m/s^3) | AUJ (m/s^2) | foot skating |\n|---|---|---|---|\n");
    std::printf("| composed timeline, transition window | %.1f | %.2f | %.3f |\n",
                composedJerk.meanPeak(), composedJerk.meanArea(), composedSkate.ratio());
    std::printf("| naive concatenation, same window | %.1f | %.2f | %.3f |\n", naiveJerk.meanPeak(),
                naiveJerk.meanArea(), naiveSkate.ratio());
    if (realJerk.windows)
        std::printf("| real motion (%s), every %d-frame window | %.1f | %.2f | |\n",
                    realTake.filename().c_str(), kWindow, realJerk.meanPeak(), realJerk.meanArea());
    std::printf("| single clips | | | %.3f |\n\n", singleSkate.ratio());
    std::printf(
        "Segment recognised by the evaluator (its prompt ranked among one caption of each of "
        "the %zu contents): composed top 1 %.2f, top 3 %.2f (%d segments); single clips of the "
        "same prompts top 1 %.2f, top 3 %.2f.\n",
        candidates.size(), composedRank.rate(composedRank.top1),
        composedRank.rate(composedRank.top3), composedRank.clips, singleRank.rate(singleRank.top1),
        singleRank.rate(singleRank.top3));
    std::printf("Kept frames that differ from the given ones: %d of %d.\n", differingKept,
                keptChecked);
    std::printf(
        "60 s timeline of six prompts: %.1f s, peak memory %ld MiB (%ld MiB after "
        "loading the model).\n",
        minuteSeconds, minuteRss, loadedRss);
    return 0;
}
