#include "train/optimizer_state.hpp"

#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace come::train {

namespace {

// The key LibTorch uses for a parameter's state: a pointer (2.x) or the pointer printed with
// operator<< (1.13's c10::guts::to_string does exactly that).
template <class Map>
typename Map::key_type stateKey(const Map&, const torch::Tensor& p) {
    using Key = typename Map::key_type;
    if constexpr (std::is_same_v<Key, std::string>) {
        std::ostringstream os;
        os << p.unsafeGetTensorImpl();
        return os.str();
    } else {
        return static_cast<Key>(p.unsafeGetTensorImpl());
    }
}

}  // namespace

AdamWState exportAdamWState(const torch::optim::AdamW& optimizer, const NamedTensors& params) {
    AdamWState out;
    const auto& state = optimizer.state();
    for (const auto& [name, p] : params) {
        auto it = state.find(stateKey(state, p));
        if (it == state.end()) continue;
        const auto& s = static_cast<const torch::optim::AdamWParamState&>(*it->second);
        out.steps[name] = static_cast<int64_t>(s.step());
        out.tensors.emplace_back("exp_avg." + name, s.exp_avg());
        out.tensors.emplace_back("exp_avg_sq." + name, s.exp_avg_sq());
        if (s.max_exp_avg_sq().defined())
            out.tensors.emplace_back("max_exp_avg_sq." + name, s.max_exp_avg_sq());
    }
    return out;
}

void importAdamWState(torch::optim::AdamW& optimizer, const NamedTensors& params,
                      const std::map<std::string, torch::Tensor>& tensors,
                      const std::map<std::string, int64_t>& steps, const std::string& source) {
    auto& state = optimizer.state();
    std::set<std::string> used;
    auto fetch = [&](const std::string& key, const torch::Tensor& p,
                     bool required) -> torch::Tensor {
        auto it = tensors.find(key);
        if (it == tensors.end()) {
            if (required) throw std::runtime_error(source + ": optimizer state lacks " + key);
            return {};
        }
        if (it->second.sizes() != p.sizes())
            throw std::runtime_error(source + ": optimizer tensor " + key + " has shape " +
                                     c10::str(it->second.sizes()) + ", the parameter has " +
                                     c10::str(p.sizes()));
        used.insert(key);
        return it->second.to(p.device(), p.scalar_type()).clone();
    };
    std::set<std::string> names;
    state.clear();
    for (const auto& [name, p] : params) {
        names.insert(name);
        auto step = steps.find(name);
        if (step == steps.end()) {
            if (tensors.count("exp_avg." + name))
                throw std::runtime_error(source + ": optimizer state for " + name +
                                         " has tensors but no step count");
            continue;
        }
        if (step->second < 0)
            throw std::runtime_error(source + ": optimizer step of " + name + " is negative");
        auto s = std::make_unique<torch::optim::AdamWParamState>();
        s->step(step->second);
        s->exp_avg(fetch("exp_avg." + name, p, true));
        s->exp_avg_sq(fetch("exp_avg_sq." + name, p, true));
        if (auto m = fetch("max_exp_avg_sq." + name, p, false); m.defined()) s->max_exp_avg_sq(m);
        state[stateKey(state, p)] = std::move(s);
    }
    for (const auto& [name, count] : steps)
        if (!names.count(name))
            throw std::runtime_error(source + ": optimizer state names " + name +
                                     ", which is not a trainable parameter of this model");
    for (const auto& [key, t] : tensors)
        if (!used.count(key))
            throw std::runtime_error(source + ": unexpected optimizer tensor " + key);
}

}  // namespace come::train
