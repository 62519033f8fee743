#include "eval/evaluator_training.hpp"

#include <cstdio>
#include <random>
#include <stdexcept>

#include "come/skeleton/clip_window.hpp"
#include "eval/matching.hpp"
#include "tensor/module_state.hpp"
#include "train/trainer.hpp"

namespace come::eval {
namespace {

std::vector<const DatasetItem*> usable(const std::vector<const DatasetItem*>& items) {
    std::vector<const DatasetItem*> out;
    for (const DatasetItem* item : items)
        if (!item->texts.empty() && item->features.frames >= kEvaluatorUnit) out.push_back(item);
    return out;
}

}  // namespace

nlohmann::json EvaluatorQuality::toJson() const {
    return {{"r_precision_top1", top1},
            {"r_precision_top2", top2},
            {"r_precision_top3", top3},
            {"mm_dist", mmDist},
            {"clips", clips}};
}

EvaluatorQuality evaluatorQuality(TrainedEvaluator& evaluator,
                                  const std::vector<const DatasetItem*>& itemsIn) {
    const auto items = usable(itemsIn);
    if (items.size() < static_cast<size_t>(kRPrecisionBatch))
        throw std::invalid_argument(
            "evaluator quality needs at least 32 clips with captions, got " +
            std::to_string(items.size()));
    std::vector<FeatureClip> clips;
    std::vector<const DatasetText*> texts;
    for (const DatasetItem* item : items) {
        const FrameWindow w = evaluationWindow(item->features.frames);
        clips.push_back(clipWindow(item->features, w.start, w.length));
        texts.push_back(&item->texts.front());
    }
    std::vector<const FeatureClip*> ptrs;
    for (const auto& c : clips) ptrs.push_back(&c);
    const torch::Tensor m = evaluator.embedMotions(ptrs);
    const torch::Tensor t = evaluator.embedTexts(texts);
    const RPrecision r = rPrecision(m, t);
    EvaluatorQuality q;
    q.top1 = r.topK[0];
    q.top2 = r.topK[1];
    q.top3 = r.topK[2];
    q.mmDist = mmDist(m, t);
    q.clips = r.batches * kRPrecisionBatch;
    return q;
}

EvaluatorTrainingResult trainEvaluator(const std::vector<const DatasetItem*>& trainIn,
                                       const std::vector<const DatasetItem*>& validation,
                                       const EvaluatorTrainingOptions& options,
                                       const std::filesystem::path& runDir,
                                       const std::filesystem::path& outDir,
                                       const nlohmann::json& provenance) {
    const auto trainItems = usable(trainIn);
    if (trainItems.size() < 2)
        throw std::invalid_argument("evaluator training needs at least 2 captioned clips");
    std::vector<const DatasetText*> allTexts;
    std::vector<const FeatureClip*> allClips;
    for (const DatasetItem* item : trainItems) {
        for (const auto& t : item->texts) allTexts.push_back(&t);
        allClips.push_back(&item->features);
    }
    TrainedEvaluator evaluator(options.model, CaptionVocabulary::build(allTexts),
                               computeNormalizationStats(allClips));

    train::Trainer trainer(options.train, *evaluator.model(), runDir);
    std::vector<std::string> contents, styles;
    for (const DatasetItem* item : trainItems) {
        contents.push_back(item->content);
        styles.push_back(item->style);
    }
    const auto weights =
        train::balancedSampleWeights(options.balance, contents, styles, "evaluator training data");
    const std::string report = train::balanceReport(options.balance, contents, styles, weights);
    if (!report.empty()) std::fprintf(stderr, "%s", report.c_str());
    trainer.setDatasetSize(static_cast<int64_t>(trainItems.size()), weights);
    nlohmann::json stage = {{"stage", "evaluator"},
                            {"model", evaluator.model()->config().toJson()},
                            {"balance", options.balance.toJson()}};
    trainer.setStageConfig(stage);
    trainer.onStep([&](train::StepContext& ctx) {
        std::vector<FeatureClip> crops;
        std::vector<const DatasetText*> texts;
        for (size_t i = 0; i < ctx.indices.size(); ++i) {
            const DatasetItem* item = trainItems[static_cast<size_t>(ctx.indices[i])];
            torch::Generator g = ctx.sampleGenerator(static_cast<int64_t>(i));
            std::mt19937_64 rng(static_cast<uint64_t>(
                torch::randint(0, std::numeric_limits<int64_t>::max(), {1}, g).item<int64_t>()));
            const FrameWindow w = trainingWindow(item->features.frames, rng, kMaxFrames,
                                                 std::min(kMinFrames, item->features.frames));
            crops.push_back(clipWindow(item->features, w.start, w.length));
            texts.push_back(&item->texts[uniformBelow(rng, item->texts.size())]);
        }
        std::vector<const FeatureClip*> ptrs;
        for (const auto& c : crops) ptrs.push_back(&c);
        const auto n = static_cast<int64_t>(texts.size());
        torch::Tensor same = torch::zeros({n, n}, torch::kBool);
        for (int64_t a = 0; a < n; ++a)
            for (int64_t b = 0; b < n; ++b)
                if (texts[static_cast<size_t>(a)]->caption ==
                    texts[static_cast<size_t>(b)]->caption)
                    same[a][b] = true;
        auto& model = evaluator.model();
        const torch::Tensor m = model->motion->forward(evaluator.motionBatch(ptrs));
        const torch::Tensor t = model->text->forward(evaluator.captionBatch(texts));
        const torch::Tensor loss = model->contrastiveLoss(m, t, same);
        return train::Losses{{"loss", loss}};
    });
    if (validation.size() >= static_cast<size_t>(kRPrecisionBatch)) {
        trainer.onValidate([&](const train::ValContext&) {
            const EvaluatorQuality q = evaluatorQuality(evaluator, validation);
            evaluator.model()->train();
            return train::Values{{"top1", q.top1}, {"top3", q.top3}, {"mm_dist", q.mmDist}};
        });
    }
    train::RunOptions run;
    run.resume = options.resume;
    const train::RunResult result = trainer.run(run);

    // Ship the EMA weights (the trainer's validation uses them too).
    {
        torch::NoGradGuard noGrad;
        const NamedTensors shipped = trainer.modelTensors(/*useEma=*/options.train.emaDecay > 0);
        std::map<std::string, torch::Tensor> byName(shipped.begin(), shipped.end());
        loadModuleState(*evaluator.model(), byName, "trainer weights");
    }
    EvaluatorTrainingResult out;
    out.steps = result.endStep;
    out.seconds = result.seconds;
    nlohmann::json training = provenance;
    training["steps"] = result.endStep;
    training["train_clips"] = trainItems.size();
    if (validation.size() >= static_cast<size_t>(kRPrecisionBatch)) {
        out.validation = evaluatorQuality(evaluator, validation);
        training["validation"] = out.validation.toJson();
    }
    evaluator.save(outDir, training);
    return out;
}

}  // namespace come::eval
