#pragma once
// Hyperparameters of the three networks (MoCMAE, ccDIT, COME-ControlNet) as plain structs whose
// defaults are the paper's values (COME, Sec. 4-5, Tables 4-5; open values settled in
// docs/come-method.md). Saved as JSON next to the weights; reading rejects unknown, mistyped and
// out-of-range fields with an error naming the field.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace come::model {

// Motion autoencoder. Encoder: Conv1D in, ResBlocks, `downsampleLayers` strided convs (x2 each),
// Transformer blocks, projection to `latentDim`. Decoder: convs, nearest upsampling, Conv1D out.
struct MoCmaeConfig {
    int64_t inputDim = 263;         // HumanML3D feature size
    int64_t maxFrames = 196;        // longest clip accepted (HumanML3D: 196 frames, 20 fps)
    int64_t width = 512;            // conv / Transformer channels (paper silent; MoMask's)
    int64_t latentDim = 32;         // C (paper silent; method card: 16..64)
    int64_t downsampleLayers = 2;   // 2 strided convs: temporal factor 4 (paper)
    int64_t resBlocksPerStage = 3;  // ResBlocks after each strided conv / before each upsample
    int64_t dilationGrowth = 3;     // dilation of the i-th ResBlock in a stage: growth^i
    int64_t encoderTransformerLayers = 4;  // paper: 4; 0 = the "w/o TranBlock" ablation
    int64_t decoderTransformerLayers = 0;  // paper: 0; > 0 = the symmetric MoCMAE* variant
    int64_t heads = 8;
    int64_t ffMultiplier = 4;  // Transformer MLP width = ffMultiplier * width
    double dropout = 0.1;
    // Masked motion modelling (MMM): a second branch sees the clip with this fraction of its
    // valid frames replaced by a learned mask token. useMasking = false is the "w/o MMM" ablation:
    // the second branch then sees the full clip (dropout is its only perturbation).
    bool useMasking = true;
    double maskRatio = 0.5;
    double maskedReconstructionWeight = 1.0;  // the masked branch also reconstructs the full clip
    // Contrastive learning (CL, Eq. 5), symmetric InfoNCE over the batch.
    bool useContrastive = true;
    double contrastiveWeight = 0.1;  // lambda (paper's best of 1 / 0.1 / 0.01)
    double temperature = 0.1;        // tau
    // Reconstruction (Eq. 4): SmoothL1(X, X_rec) + alpha * SmoothL1(V(X), V(X_rec)).
    double velocityWeight = 0.5;  // alpha
    double smoothL1Beta = 1.0;
    // MoCMVAE variant (Eq. 7): the encoder predicts mean and log-variance, plus eta * KL.
    bool variational = false;
    double klWeight = 1e-4;  // eta
};

// Denoiser in the MoCMAE latent space.
struct CcditConfig {
    int64_t latentDim = 32;        // C: must equal MoCmaeConfig::latentDim
    int64_t maxLatentTokens = 49;  // 196 frames / 4
    int64_t width = 512;           // paper: 512
    int64_t depth = 10;            // paper: 10 blocks
    int64_t heads = 8;
    int64_t mlpMultiplier = 4;
    double dropout = 0.1;
    std::string positionEmbedding = "sinusoidal";  // "sinusoidal" | "learned"
    int64_t timestepFrequencyDim = 256;  // sinusoidal timestep features before the MLP (DiT)
    int64_t numTrainTimesteps = 1000;    // timesteps the net is trained on (t in [0, N))
    int64_t sentenceDim = 512;           // CLIP ViT-B/32 projected end-of-text feature
    int64_t wordDim = 512;               // CLIP per-token feature
    int64_t maxWords = 77;               // CLIP context
    // Table 5 ablations.
    bool useSentence = true;            // false: "w/o sentence" (AdaLN sees the timestep only)
    bool useWordCrossAttention = true;  // false: "w/o word"
    bool useSkip = true;                // false: "w/o skip"
    std::string blockType = "ccdit";    // "ccdit" | "dit" (plain DiT: words in-context)
    // Diffusion-side choices the trainer and sampler read (the network is the same for all).
    std::string target = "v";  // "v" | "eps" | "x0"
    bool zeroTerminalSnr = true;
    bool useStableMinSnr = true;
    double minSnrGamma = 4.0;               // gamma (Eq. 9)
    double minSnrPhi = 2.0;                 // phi (Eq. 9; Table 5's second sweep)
    double conditionDropProbability = 0.1;  // classifier-free guidance training
    double guidanceScale = 2.5;             // CFG at sampling (HumanML3D)
    // A consistency-distilled student (diffusion/lcm): the guidance scale is an input, embedded
    // like the timestep and added to the AdaLN condition, instead of two guided branches.
    bool guidanceInput = false;
};

// Trajectory ControlNet (MotionLCM style) on top of a ccDIT.
struct ControlNetConfig {
    int64_t controlDim = 4;        // pelvis x, y, z in the clip's global frame + mask
    int64_t downsampleLayers = 2;  // frames -> latent rate: must equal MoCMAE's
    int64_t hiddenDim = 128;       // control encoder channels before the projection to width
    double controlScale = 1.0;     // residual scale at inference
};

// The three configs of one model, with the cross-config constraints checked.
struct ModelConfig {
    MoCmaeConfig mocmae;
    CcditConfig ccdit;
    ControlNetConfig controlnet;
};

// Throw std::runtime_error naming the field when a value is out of range.
void validate(const MoCmaeConfig& config);
void validate(const CcditConfig& config);
void validate(const ControlNetConfig& config);
void validate(const ModelConfig& config);

nlohmann::json toJson(const MoCmaeConfig& config);
nlohmann::json toJson(const CcditConfig& config);
nlohmann::json toJson(const ControlNetConfig& config);
nlohmann::json toJson(const ModelConfig& config);

// Missing fields keep their defaults; unknown or mistyped fields throw naming `context.field`.
MoCmaeConfig moCmaeConfigFromJson(const nlohmann::json& json,
                                  const std::string& context = "mocmae");
CcditConfig ccditConfigFromJson(const nlohmann::json& json, const std::string& context = "ccdit");
ControlNetConfig controlNetConfigFromJson(const nlohmann::json& json,
                                          const std::string& context = "controlnet");
ModelConfig modelConfigFromJson(const nlohmann::json& json, const std::string& context = "model");

// Named configurations: "paper" (the paper's sizes), "embedded" (CPU scale, shipped default),
// "tiny" (unit tests). Throws listing the known names.
ModelConfig modelConfigByName(const std::string& name);

// config.json next to the weights (bounded read; atomic write).
ModelConfig loadModelConfig(const std::filesystem::path& path);
void saveModelConfig(const std::filesystem::path& path, const ModelConfig& config);

}  // namespace come::model
