#include "train/stages/consistency_distillation.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "diffusion/lcm.hpp"
#include "runtime/conditioned_network.hpp"
#include "train/rng_state.hpp"

namespace come::stages {

ConsistencyDistillation::ConsistencyDistillation(const LoadedModel& teacher,
                                                 std::shared_ptr<const text::TextEncoder> text,
                                                 const StudentSpec& student)
    : teacher_(teacher),
      text_(std::move(text)),
      spec_(student),
      schedule_(teacher.manifest.schedule),
      prediction_(diffusion::parsePredictionType(teacher.manifest.config.ccdit.target)),
      grid_(diffusion::consistencyGrid(schedule_.size(), student.consistencyInterval)) {
    if (prediction_ == diffusion::PredictionType::Epsilon && schedule_.config().zeroTerminalSnr)
        throw std::invalid_argument(
            "distillation: an epsilon-predicting teacher has no clean estimate at the zero-SNR "
            "step (train it with target v or x0)");
    if (!(spec_.guidanceMin >= 0.0 && spec_.guidanceMin <= spec_.guidanceMax &&
          spec_.guidanceMax <= 100.0))
        throw std::invalid_argument("distillation: the guidance range must be within [0, 100]");
    const auto channels = teacher.manifest.config.ccdit.latentDim;
    latentMean_ = torch::tensor(teacher.manifest.latentStats.mean).view({1, 1, channels});
    latentStd_ = torch::tensor(teacher.manifest.latentStats.std).view({1, 1, channels});
    empty_ = text_->encode({std::string()});
}

int ConsistencyDistillation::maxFrames() const {
    return static_cast<int>(teacher_.manifest.config.mocmae.maxFrames);
}
int ConsistencyDistillation::frameMultiple() const {
    return 1 << teacher_.manifest.config.mocmae.downsampleLayers;
}

torch::Tensor ConsistencyDistillation::consistency(model::CcditImpl& net,
                                                   const text::TextEncoding& cond,
                                                   const torch::Tensor& latentMask,
                                                   const torch::Tensor& x, const torch::Tensor& t,
                                                   const torch::Tensor& w, torch::Device device) {
    const model::CcditPrepared p =
        net.prepare(cond.sentence.to(device), cond.words.to(device), cond.wordMask.to(device),
                    latentMask.to(device), w.to(device));
    const torch::Tensor pred = net.forward(p, x.to(device), t.to(device));
    return diffusion::consistencyFunction(schedule_, prediction_, pred, x.to(device),
                                          t.to(torch::kLong));
}

torch::Tensor ConsistencyDistillation::loss(
    model::CcditImpl& student, const MotionBatch& b,
    const std::function<torch::Generator(int64_t)>& generatorOf, torch::Device device) {
    const int64_t batch = b.x.size(0);
    const auto points = static_cast<int64_t>(grid_.size());
    torch::Tensor z, latentMask;
    std::vector<int64_t> hi, lo;
    std::vector<float> scales;
    std::vector<torch::Tensor> noise;
    torch::Tensor xHi, target;
    const text::TextEncoding cond = text_->encode(b.captions);
    {
        torch::NoGradGuard noGrad;
        model::MoCmae mocmae = teacher_.mocmae;  // a holder copy: forward() is not const
        const auto enc = mocmae->encode(b.x, b.frameMask);
        latentMask = enc.latentMask;
        z = (enc.mean - latentMean_) / latentStd_ * latentMask.unsqueeze(-1).to(torch::kFloat);
        const auto& cc = teacher_.manifest.config.ccdit;
        for (int64_t i = 0; i < batch; ++i) {
            torch::Generator g = generatorOf(i);
            const int64_t n = torch::randint(0, points, {1}, g).item<int64_t>();
            hi.push_back(grid_[static_cast<size_t>(n)]);
            lo.push_back(n > 0 ? grid_[static_cast<size_t>(n) - 1] : 0);  // 0: see `bottom`
            scales.push_back(
                static_cast<float>(spec_.guidanceMin + (spec_.guidanceMax - spec_.guidanceMin) *
                                                           torch::rand({1}, g).item<double>()));
            noise.push_back(
                torch::randn({cc.maxLatentTokens, cc.latentDim}, g).narrow(0, 0, z.size(1)));
        }
        const torch::Tensor tHi = torch::tensor(hi, torch::kLong);
        xHi = diffusion::qSample(schedule_, z, torch::stack(noise), tHi);

        // The teacher's guided prediction, both branches in one batch.
        const int64_t words = std::max(cond.words.size(1), empty_.words.size(1));
        auto [cw, cm] = padWords(cond.words, cond.wordMask, words);
        auto [uw, um] = padWords(empty_.words, empty_.wordMask, words);
        model::Ccdit teacher = teacher_.ccdit;
        const model::CcditPrepared p = teacher->prepare(
            torch::cat({cond.sentence, empty_.sentence.expand({batch, -1})}).to(device),
            torch::cat({cw, uw.expand({batch, -1, -1})}).to(device),
            torch::cat({cm, um.expand({batch, -1})}).to(device),
            torch::cat({latentMask, latentMask}).to(device));
        const torch::Tensor v2 =
            teacher->forward(p, torch::cat({xHi, xHi}).to(device),
                             torch::cat({tHi, tHi}).to(torch::kFloat).to(device));
        const torch::Tensor w = torch::tensor(scales).view({-1, 1, 1}).to(device);
        const torch::Tensor vc = v2.narrow(0, 0, batch), vu = v2.narrow(0, batch, batch);
        const torch::Tensor guided = vu + w * (vc - vu);
        // One DDIM step of the guided teacher from t_{n+1} to t_n (to the clean estimate below
        // the grid).
        const diffusion::AlphaSigma asHi = diffusion::alphaSigma(schedule_, tHi, guided);
        const torch::Tensor x0 = diffusion::convertPrediction(
            prediction_, diffusion::PredictionType::Sample, guided, xHi.to(device), asHi);
        const torch::Tensor eps = diffusion::convertPrediction(
            prediction_, diffusion::PredictionType::Epsilon, guided, xHi.to(device), asHi);
        const torch::Tensor tLo = torch::tensor(lo, torch::kLong);
        const diffusion::AlphaSigma asLo = diffusion::alphaSigma(schedule_, tLo, guided);
        // Rows at the grid's lowest point: their target is the clean estimate itself.
        const torch::Tensor bottom = (tHi == grid_.front()).view({-1, 1, 1}).to(device);
        const torch::Tensor xLo = torch::where(bottom, x0, asLo.alpha * x0 + asLo.sigma * eps);

        // The target: the student's own consistency function at x_{t_n}, without dropout.
        const bool training = student.is_training();
        student.eval();
        const torch::Tensor own = consistency(student, cond, latentMask, xLo, tLo.to(torch::kFloat),
                                              torch::tensor(scales), device);
        student.train(training);
        target = torch::where(bottom, x0, own);
    }
    const torch::Tensor f = consistency(student, cond, latentMask, xHi,
                                        torch::tensor(hi, torch::kLong).to(torch::kFloat),
                                        torch::tensor(scales), device);
    const auto m = latentMask.unsqueeze(-1).to(torch::kFloat).to(device);
    const auto perClip =
        ((f - target).pow(2) * m).sum({1, 2}) / (m.sum({1, 2}) * double(f.size(2)));
    return perClip.mean();
}

train::Values ConsistencyDistillation::heldOut(model::CcditImpl& student, const MotionClips& data,
                                               int64_t maxClips, uint64_t drawSeed,
                                               torch::Device device) {
    torch::NoGradGuard noGrad;
    const bool training = student.is_training();
    student.eval();
    double total = 0.0;
    int64_t batches = 0;
    for (int64_t begin = 0; begin < std::min(data.size(), maxClips); begin += 32) {
        std::vector<int64_t> idx;
        for (int64_t i = begin; i < std::min(data.size(), begin + 32); ++i) idx.push_back(i);
        const MotionBatch b = evaluationBatch(data, idx, maxFrames(), frameMultiple());
        total +=
            loss(
                student, b,
                [&](int64_t i) { return train::makeCpuGenerator(drawSeed + begin + i); }, device)
                .item<double>();
        ++batches;
    }
    student.train(training);
    return train::Values{{"loss", total / static_cast<double>(std::max<int64_t>(batches, 1))}};
}

}  // namespace come::stages
