#pragma once
// Small building blocks shared by MoCMAE, ccDIT and the ControlNet.
#include <torch/torch.h>

namespace come::model {

// Transformer sinusoidal features of real positions (N) -> (N, dim): [cos(p w_i), sin(p w_i)],
// w_i = maxPeriod^(-i / (dim / 2)) (the DiT / ADM timestep layout). dim must be even.
torch::Tensor sinusoidalEmbedding(const torch::Tensor& positions, int64_t dim,
                                  double maxPeriod = 10000.0);

// Linear -> activation -> dropout -> Linear.
struct MlpOptions {
    int64_t inDim = 0;
    int64_t hiddenDim = 0;
    int64_t outDim = 0;
    bool gelu = true;  // GELU (tanh approximation) inside Transformers; SiLU for embedders
    double dropout = 0.0;
};
// GELU, tanh approximation, as x * sigmoid(2 u) with u = sqrt(2 / pi) (x + 0.044715 x^3): the
// same function (tanh(u) = 2 sigmoid(2 u) - 1), 2 to 3 times faster than LibTorch's CPU kernel,
// whose tanh is not vectorised. Training (autograd), other devices and precisions use LibTorch's.
torch::Tensor geluTanh(const torch::Tensor& x);

class MlpImpl : public torch::nn::Module {
  public:
    explicit MlpImpl(const MlpOptions& options);
    torch::Tensor forward(const torch::Tensor& x);
    torch::nn::Linear& output() { return fc2_; }

  private:
    MlpOptions options_;
    torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(Mlp);

// Diffusion timestep t (B) -> sinusoidal features -> Linear, SiLU, Linear (B, width).
class TimestepEmbedderImpl : public torch::nn::Module {
  public:
    TimestepEmbedderImpl(int64_t frequencyDim, int64_t width);
    torch::Tensor forward(const torch::Tensor& t);
    // Zeroes the last layer: the embedding starts at 0 (a new input that changes nothing yet).
    void zeroOutput();

  private:
    int64_t frequencyDim_;
    Mlp mlp_{nullptr};
};
TORCH_MODULE(TimestepEmbedder);

// Residual 1D-conv block (channels-first): x + Conv1x1(ReLU(Conv3_dilated(ReLU(x)))), padded
// positions zeroed so a clip's output does not depend on the padding after it.
class ResBlock1dImpl : public torch::nn::Module {
  public:
    ResBlock1dImpl(int64_t channels, int64_t dilation, double dropout);
    // x (B, C, T) with padded positions already zero; mask (B, T).
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);

  private:
    torch::nn::Conv1d conv1_{nullptr}, conv2_{nullptr};
    torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(ResBlock1d);

// Sets every parameter of `module` to zero (AdaLN-Zero, ControlNet zero convolutions).
void zeroParameters(torch::nn::Module& module);

}  // namespace come::model
