#pragma once
// Loading CLIP text-tower weights from safetensors, in either naming: OpenAI's state_dict
// ("token_embedding.weight", "transformer.resblocks.N.attn.in_proj_weight", ...) or Hugging Face
// transformers' CLIPModel / CLIPTextModelWithProjection ("text_model.encoder.layers.N.self_attn.
// q_proj.weight", ..., "text_projection.weight" stored transposed). Every tensor is checked against
// the configuration; the first missing or mis-shaped one is named.
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>

#include "text/clip_text_model.hpp"

namespace come::text {

enum class ClipNaming { OpenAI, HuggingFace };

// Detects the naming of a tensor set; throws naming `source` when neither fits.
ClipNaming detectClipNaming(const std::map<std::string, torch::Tensor>& tensors,
                            const std::string& source);
// OpenAI-named text-tower tensors from either naming (HF q/k/v concatenated into in_proj, the
// projection transposed). Tensors outside the text tower (visual.*, vision_model.*, logit_scale,
// position_ids) are ignored; unexpected text-tower tensors (e.g. a layer beyond `config.layers`)
// are an error.
std::map<std::string, torch::Tensor> toOpenAINames(
    const std::map<std::string, torch::Tensor>& tensors, const ClipTextConfig& config,
    const std::string& source);
// The reverse (OpenAI-named text tower -> Hugging Face names), e.g. to export a converted tower.
std::map<std::string, torch::Tensor> toHuggingFaceNames(
    const std::map<std::string, torch::Tensor>& tensors, const ClipTextConfig& config);

// Copies OpenAI-named tensors into the model after checking that every parameter is present with
// its exact shape. Throws naming `source` and the first offending tensor.
void loadClipTextState(ClipTextTransformer& model,
                       const std::map<std::string, torch::Tensor>& openAINamed,
                       const std::string& source);
// Reads a safetensors file (either naming) into the model.
ClipNaming loadClipTextWeights(ClipTextTransformer& model, const std::filesystem::path& path);

}  // namespace come::text
