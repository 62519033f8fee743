#pragma once
// ccDIT: the cross-condition diffusion transformer (paper Sec. 4.2) denoising MoCMAE latents.
//   tokens: Linear(C -> width) + position embedding (sinusoidal or learned)
//   global condition c = MLP(sinusoidal(t)) + MLP(sentence)  -> AdaLN-Zero in every block
//   words: Linear(wordDim -> width) -> cross-attention in every block, with the word mask
//   U-ViT long skips: block i's output is concatenated to block N-1-i's input and projected
//   back to the width (pairs i < (N-1)/2, so no block is paired with its neighbour)
//   head: AdaLN (zero-init) + Linear(width -> C) (zero-init): the prediction starts at 0
//   a distilled student (guidanceInput) adds MLP(sinusoidal(100 w)) of its guidance scale w to
//   c, zero-initialised so that a student copied from its teacher starts as the teacher
// The target (v, eps or x0) is the diffusion side's choice; the network is the same.
//
// Table 5's "DIT" block (blockType "dit"): the plain DiT backbone where the word features are
// put in context, i.e. prepended to the latent tokens as one sequence through the same
// adaLN-Zero self-attention blocks (DiT's in-context conditioning) and dropped at the end; no
// cross-attention. This keeps the word information (unlike "w/o word") and isolates the ccDIT
// block design, which is how the paper's ablation reads.
#include "model/ccdit_block.hpp"
#include "model/config.hpp"
#include "model/layers.hpp"

#include <vector>

namespace come::model {

// ControlNet outputs, one (B, N, width) tensor per ccDIT block, added to that block's output
// (latent tokens only). The control scale is applied by whoever builds them.
struct ControlResiduals {
    std::vector<torch::Tensor> blocks;
};

// Everything of a forward pass that does not depend on the noisy latents or the timestep,
// computed once per generation (and once per forward in training): the sentence condition, the
// words' cross-attention keys and values, the masks, the stacked projections, and, for the
// sampler's known timesteps, every block's AdaLN rows.
struct CcditPrepared {
    int64_t batch = 0;
    torch::Tensor latentMask;  // (B, N) bool
    // (B, width): the sentence's part of the AdaLN condition plus the guidance scale's (a
    // student); undefined with neither input.
    torch::Tensor rowCondition;
    torch::Tensor words, wordMask;  // projected words (B, W, width) and (B, W); in-context mode
    KeyMask tokenMask;              // over the blocks' tokens (words first in in-context mode)
    KeyMask wordKeyMask;            // over the words, for cross-attention
    // Every block's AdaLN layer and the head's stacked into one, the 1 of "1 + scale" in the bias.
    StackedProjection modulation;
    std::vector<CcditBlockPrepared> blocks;
    // AdaLN rows (B, total) at each precomputed timestep (see precomputeTimesteps).
    std::vector<std::pair<float, torch::Tensor>> modulationAt;
};

class CcditImpl : public torch::nn::Module {
  public:
    // withOutputHead = false builds the trunk only (the ControlNet's trainable copy).
    explicit CcditImpl(const CcditConfig& config, bool withOutputHead = true);

    // x (B, N, C) noisy latents; t (B) timesteps (integer or real); sentence (B, sentenceDim);
    // words (B, W, wordDim) with wordMask (B, W) (true = a real word); latentMask (B, N).
    // Inputs the configuration does not use (sentence, words) may be undefined. A student
    // (config().guidanceInput) needs prepare()'s guidance scales.
    // Returns the prediction (B, N, C), zero on padded tokens.
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& t,
                          const torch::Tensor& sentence, const torch::Tensor& words,
                          const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                          const ControlResiduals* control = nullptr);

    // forward() in two parts: what stays fixed over a generation's steps, once; then per step.
    // `guidance` (B) float: a student's guidance scale per row (required by one, refused
    // otherwise).
    CcditPrepared prepare(const torch::Tensor& sentence, const torch::Tensor& words,
                          const torch::Tensor& wordMask, const torch::Tensor& latentMask,
                          const torch::Tensor& guidance = {});
    // Computes the AdaLN rows of these timesteps in one product (the weights read once rather
    // than once per step); forward() at a timestep in the table uses them when t is on the CPU
    // (readable without a device sync). Skipped when the table would pass 64 MB.
    void precomputeTimesteps(CcditPrepared& prepared, const std::vector<double>& timesteps);
    torch::Tensor forward(const CcditPrepared& prepared, const torch::Tensor& x,
                          const torch::Tensor& t, const ControlResiduals* control = nullptr);

    // The stages of forward(), for the ControlNet.
    void checkLatents(const CcditPrepared& prepared, const torch::Tensor& x,
                      const torch::Tensor& t) const;
    torch::Tensor embedTokens(const torch::Tensor& x);
    // (B, total) AdaLN rows of all blocks (and the head) at timesteps t (B).
    torch::Tensor modulation(const CcditPrepared& prepared, const torch::Tensor& t);
    // Runs all blocks with skips; adds control->blocks[i] to block i's output; records each
    // block's (latent-token) output in blockOutputs when given. Returns the last hidden state.
    torch::Tensor runBlocks(const torch::Tensor& tokens, const torch::Tensor& modulation,
                            const CcditPrepared& prepared, const ControlResiduals* control,
                            std::vector<torch::Tensor>* blockOutputs);
    torch::Tensor outputHead(const torch::Tensor& hidden, const torch::Tensor& modulation,
                             const CcditPrepared& prepared);

    const CcditConfig& config() const { return config_; }
    bool usesWords() const { return config_.useWordCrossAttention; }
    bool wordsInContext() const { return usesWords() && config_.blockType == "dit"; }
    // Index of the block whose output feeds block j's input through a long skip, or -1.
    int64_t skipSource(int64_t block) const;

  private:
    void checkConditions(const torch::Tensor& sentence, const torch::Tensor& words,
                         const torch::Tensor& wordMask, const torch::Tensor& latentMask) const;
    StackedProjection stackModulation() const;
    torch::Tensor conditionAt(const CcditPrepared& prepared, const torch::Tensor& t);

    CcditConfig config_;
    bool withOutputHead_;
    int64_t numSkips_ = 0;
    torch::nn::Linear inputProj_{nullptr};
    torch::Tensor positionEmbedding_;  // learned (maxLatentTokens, width), else undefined
    TimestepEmbedder timeEmbed_{nullptr};
    TimestepEmbedder guidanceEmbed_{nullptr};  // a student's
    Mlp sentenceEmbed_{nullptr};
    torch::nn::Linear wordProj_{nullptr};
    torch::nn::ModuleList blocks_{nullptr};
    torch::nn::ModuleList skips_{nullptr};  // skips[i]: Linear(2 width -> width) into block N-1-i
    torch::nn::LayerNorm finalNorm_{nullptr};
    torch::nn::Linear finalAdaLn_{nullptr}, outputProj_{nullptr};
};
TORCH_MODULE(Ccdit);

}  // namespace come::model
