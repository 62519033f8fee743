#pragma once
// Exponential moving average of the trainable parameters (rate 0.999 by default): evaluation
// and the exported model use the averaged weights, which are smoother than the last iterate.
#include <torch/torch.h>

#include <map>
#include <string>

#include "tensor/safetensors_torch.hpp"

namespace come::train {

class Ema {
  public:
    // Starts as a copy of `params` (the live tensors are remembered for update/apply).
    Ema(const NamedTensors& params, double decay);

    double decay() const { return decay_; }
    // shadow = decay * shadow + (1 - decay) * param, for every parameter.
    void update();
    // The averaged weights under the parameters' names.
    const NamedTensors& shadow() const { return shadow_; }
    // Replaces the averaged weights (checkpoint resume); shapes are checked, errors name `source`.
    void load(const std::map<std::string, torch::Tensor>& tensors, const std::string& source);

    // While alive, the live parameters hold the averaged weights; the destructor puts the
    // trained weights back (also on exceptions), so evaluation cannot leak EMA into training.
    class Applied {
      public:
        explicit Applied(Ema& ema);
        ~Applied();
        Applied(const Applied&) = delete;
        Applied& operator=(const Applied&) = delete;

      private:
        Ema& ema_;
        std::vector<torch::Tensor> backup_;
    };

  private:
    NamedTensors params_;
    NamedTensors shadow_;
    double decay_;
};

}  // namespace come::train
