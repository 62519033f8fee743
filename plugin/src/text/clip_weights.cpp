#include "text/clip_weights.hpp"

#include <set>
#include <stdexcept>

#include "tensor/safetensors_torch.hpp"

namespace come::text {

namespace {

const std::string kHfPrefix = "text_model.";

bool startsWith(const std::string& s, std::string_view prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}

// Whether an OpenAI-style name belongs to the text tower (and so must be expected).
bool isOpenAITextName(const std::string& name) {
    return startsWith(name, "transformer.") || startsWith(name, "token_embedding.") ||
           name == "positional_embedding" || startsWith(name, "ln_final.") ||
           name == "text_projection";
}

[[noreturn]] void failClipWeights(const std::string& source, const std::string& what) {
    throw std::runtime_error(source + ": CLIP text weights: " + what);
}

const torch::Tensor& need(const std::map<std::string, torch::Tensor>& tensors,
                          const std::string& name, const std::string& source) {
    const auto it = tensors.find(name);
    if (it == tensors.end()) failClipWeights(source, "missing tensor '" + name + "'");
    return it->second;
}

}  // namespace

ClipNaming detectClipNaming(const std::map<std::string, torch::Tensor>& tensors,
                            const std::string& source) {
    if (tensors.count("text_model.embeddings.token_embedding.weight"))
        return ClipNaming::HuggingFace;
    if (tensors.count("token_embedding.weight")) return ClipNaming::OpenAI;
    failClipWeights(
        source,
        "neither 'token_embedding.weight' (OpenAI naming) nor "
        "'text_model.embeddings.token_embedding.weight' (Hugging Face naming) is present");
}

std::map<std::string, torch::Tensor> toOpenAINames(
    const std::map<std::string, torch::Tensor>& tensors, const ClipTextConfig& config,
    const std::string& source) {
    std::map<std::string, torch::Tensor> out;
    if (detectClipNaming(tensors, source) == ClipNaming::OpenAI) {
        for (const auto& [name, tensor] : tensors)
            if (isOpenAITextName(name)) out.emplace(name, tensor);
        return out;
    }
    std::set<std::string> used;
    auto take = [&](const std::string& name) -> const torch::Tensor& {
        used.insert(name);
        return need(tensors, name, source);
    };
    auto copy = [&](const std::string& hf, const std::string& openai) { out[openai] = take(hf); };
    copy("text_model.embeddings.token_embedding.weight", "token_embedding.weight");
    copy("text_model.embeddings.position_embedding.weight", "positional_embedding");
    for (int64_t i = 0; i < config.layers; ++i) {
        const std::string hf = kHfPrefix + "encoder.layers." + std::to_string(i) + ".";
        const std::string oa = "transformer.resblocks." + std::to_string(i) + ".";
        for (const char* part : {"weight", "bias"}) {
            const std::string p = part;
            const auto& q = take(hf + "self_attn.q_proj." + p);
            const auto& k = take(hf + "self_attn.k_proj." + p);
            const auto& v = take(hf + "self_attn.v_proj." + p);
            if (q.sizes() != k.sizes() || q.sizes() != v.sizes() || q.dim() < 1)
                failClipWeights(source,
                                "'" + hf + "self_attn.{q,k,v}_proj." + p + "' differ in shape");
            out[oa + "attn.in_proj_" + p] = torch::cat({q, k, v}, 0);
            copy(hf + "self_attn.out_proj." + p, oa + "attn.out_proj." + p);
            copy(hf + "layer_norm1." + p, oa + "ln_1." + p);
            copy(hf + "layer_norm2." + p, oa + "ln_2." + p);
            copy(hf + "mlp.fc1." + p, oa + "mlp.c_fc." + p);
            copy(hf + "mlp.fc2." + p, oa + "mlp.c_proj." + p);
        }
    }
    copy(kHfPrefix + "final_layer_norm.weight", "ln_final.weight");
    copy(kHfPrefix + "final_layer_norm.bias", "ln_final.bias");
    const auto& projection = take("text_projection.weight");  // [embed, width]: y = x W^T
    if (projection.dim() != 2)
        failClipWeights(source, "'text_projection.weight' has shape " +
                                    c10::str(projection.sizes()) + ", expected 2 dimensions");
    out["text_projection"] = projection.t().contiguous();
    for (const auto& [name, tensor] : tensors) {
        if (used.count(name) || name == kHfPrefix + "embeddings.position_ids") continue;
        if (startsWith(name, kHfPrefix))
            failClipWeights(source, "unexpected tensor '" + name + "' for a " +
                                        std::to_string(config.layers) + "-layer text tower");
    }
    return out;
}

std::map<std::string, torch::Tensor> toHuggingFaceNames(
    const std::map<std::string, torch::Tensor>& t, const ClipTextConfig& config) {
    const std::string source = "(OpenAI-named tensors)";
    std::map<std::string, torch::Tensor> out;
    out["text_model.embeddings.token_embedding.weight"] = need(t, "token_embedding.weight", source);
    out["text_model.embeddings.position_embedding.weight"] =
        need(t, "positional_embedding", source);
    for (int64_t i = 0; i < config.layers; ++i) {
        const std::string hf = kHfPrefix + "encoder.layers." + std::to_string(i) + ".";
        const std::string oa = "transformer.resblocks." + std::to_string(i) + ".";
        for (const char* part : {"weight", "bias"}) {
            const std::string p = part;
            const auto qkv = need(t, oa + "attn.in_proj_" + p, source).chunk(3, 0);
            out[hf + "self_attn.q_proj." + p] = qkv[0].contiguous();
            out[hf + "self_attn.k_proj." + p] = qkv[1].contiguous();
            out[hf + "self_attn.v_proj." + p] = qkv[2].contiguous();
            out[hf + "self_attn.out_proj." + p] = need(t, oa + "attn.out_proj." + p, source);
            out[hf + "layer_norm1." + p] = need(t, oa + "ln_1." + p, source);
            out[hf + "layer_norm2." + p] = need(t, oa + "ln_2." + p, source);
            out[hf + "mlp.fc1." + p] = need(t, oa + "mlp.c_fc." + p, source);
            out[hf + "mlp.fc2." + p] = need(t, oa + "mlp.c_proj." + p, source);
        }
    }
    out[kHfPrefix + "final_layer_norm.weight"] = need(t, "ln_final.weight", source);
    out[kHfPrefix + "final_layer_norm.bias"] = need(t, "ln_final.bias", source);
    out["text_projection.weight"] = need(t, "text_projection", source).t().contiguous();
    return out;
}

void loadClipTextState(ClipTextTransformer& model,
                       const std::map<std::string, torch::Tensor>& tensors,
                       const std::string& source) {
    torch::NoGradGuard noGrad;
    const auto params = model->named_parameters(/*recurse=*/true);
    // Check everything before changing anything, so a bad file leaves the model untouched.
    for (const auto& item : params) {
        const auto& tensor = need(tensors, item.key(), source);
        if (tensor.sizes() != item.value().sizes())
            failClipWeights(source, "tensor '" + item.key() + "' has shape " +
                                        c10::str(tensor.sizes()) + ", the configuration needs " +
                                        c10::str(item.value().sizes()));
        if (!tensor.is_floating_point())
            failClipWeights(source, "tensor '" + item.key() + "' is not floating point");
    }
    for (const auto& [name, tensor] : tensors)
        if (isOpenAITextName(name) && !params.contains(name))
            failClipWeights(source, "unexpected tensor '" + name + "' for a " +
                                        std::to_string(model->config().layers) +
                                        "-layer text tower");
    for (const auto& item : params) item.value().copy_(tensors.at(item.key()));
}

ClipNaming loadClipTextWeights(ClipTextTransformer& model, const std::filesystem::path& path) {
    const auto tensors = come::loadTensors(path);
    const auto naming = detectClipNaming(tensors, path.string());
    loadClipTextState(model, toOpenAINames(tensors, model->config(), path.string()), path.string());
    return naming;
}

}  // namespace come::text
