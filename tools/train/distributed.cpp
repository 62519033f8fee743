#include "train/distributed.hpp"

#include <cstdlib>
#include <stdexcept>

#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#ifdef USE_C10D_GLOO
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#endif
#ifdef USE_C10D_NCCL
// LibTorch 2.16 moved its NCCL process group to c10d/nccl2 (communicators made when the group is
// bound to its device); earlier versions have it in c10d, made eagerly.
#if __has_include(<torch/csrc/distributed/c10d/nccl2/ProcessGroupNCCL.hpp>)
#include <torch/csrc/distributed/c10d/nccl2/ProcessGroupNCCL.hpp>
#define COME_NCCL_BOUND_TO_DEVICE 1
using NcclProcessGroup = c10d::nccl2::ProcessGroupNCCL;
#else
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
using NcclProcessGroup = c10d::ProcessGroupNCCL;
#endif
#endif

namespace come::train {

namespace {

int envInt(const char* name, int fallback, int lo, int hi, bool* present = nullptr) {
    const char* v = std::getenv(name);
    if (present) *present = v != nullptr && *v != '\0';
    if (!v || !*v) return fallback;
    char* end = nullptr;
    errno = 0;
    const long x = std::strtol(v, &end, 10);
    if (errno != 0 || end == v || *end != '\0' || x < lo || x > hi)
        throw std::runtime_error(std::string("environment variable ") + name + "='" + v +
                                 "' must be an integer in [" + std::to_string(lo) + ", " +
                                 std::to_string(hi) + "]");
    return static_cast<int>(x);
}

}  // namespace

DistributedEnv DistributedEnv::fromEnvironment() {
    DistributedEnv env;
    bool hasRank = false, hasWorld = false;
    env.worldSize = envInt("WORLD_SIZE", 1, 1, 65536, &hasWorld);
    env.rank = envInt("RANK", 0, 0, 65535, &hasRank);
    if (hasRank != hasWorld && env.worldSize > 1)
        throw std::runtime_error("environment: RANK and WORLD_SIZE must be set together");
    if (env.rank >= env.worldSize)
        throw std::runtime_error("environment: RANK=" + std::to_string(env.rank) +
                                 " is not below WORLD_SIZE=" + std::to_string(env.worldSize));
    env.localRank = envInt("LOCAL_RANK", env.rank, 0, 65535);
    if (const char* addr = std::getenv("MASTER_ADDR"); addr && *addr) {
        env.masterAddr = addr;
        if (env.masterAddr.size() > 255)
            throw std::runtime_error("environment: MASTER_ADDR is longer than 255 characters");
    } else if (env.enabled()) {
        throw std::runtime_error("environment: WORLD_SIZE > 1 needs MASTER_ADDR");
    }
    bool hasPort = false;
    env.masterPort = envInt("MASTER_PORT", 29500, 1, 65535, &hasPort);
    if (env.enabled() && !hasPort)
        throw std::runtime_error("environment: WORLD_SIZE > 1 needs MASTER_PORT");
    return env;
}

bool hasDistributedBackend(const std::string& name) {
#ifdef USE_C10D_GLOO
    if (name == "gloo") return true;
#endif
#ifdef USE_C10D_NCCL
    if (name == "nccl") return true;
#endif
    return false;
}

struct Distributed::Backend {
    virtual ~Backend() = default;
    virtual void allreduce(std::vector<at::Tensor>& tensors) = 0;  // sum, in place, waits
    virtual void broadcast(std::vector<at::Tensor>& tensors) = 0;  // from rank 0, waits
    virtual void barrier() = 0;
};

namespace {

// The process-group classes derive from ProcessGroup (1.13) or Backend (2.x); a template over
// the concrete class sidesteps the difference.
template <class Group>
struct GroupBackend : Distributed::Backend {
    c10::intrusive_ptr<c10d::Store> store;
    c10::intrusive_ptr<Group> group;
    void allreduce(std::vector<at::Tensor>& tensors) override {
        c10d::AllreduceOptions opts;
        opts.reduceOp = c10d::ReduceOp::SUM;
        group->allreduce(tensors, opts)->wait();
    }
    void broadcast(std::vector<at::Tensor>& tensors) override {
        c10d::BroadcastOptions opts;
        opts.rootRank = 0;
        group->broadcast(tensors, opts)->wait();
    }
    void barrier() override { group->barrier()->wait(); }
};

}  // namespace

Distributed::Distributed() = default;
Distributed::~Distributed() = default;

Distributed::Distributed(const DistributedEnv& env, const std::string& backend,
                         const torch::Device& device, std::chrono::milliseconds timeout)
    : rank_(env.rank), worldSize_(env.worldSize), device_(device) {
    if (!env.enabled()) return;
    std::string chosen = backend;
    if (chosen == "auto")
        chosen = device.is_cuda() && hasDistributedBackend("nccl") ? "nccl" : "gloo";
    if (chosen != "gloo" && chosen != "nccl")
        throw std::runtime_error("distributed: unknown backend '" + backend +
                                 "' (expected auto, gloo or nccl)");
    if (!hasDistributedBackend(chosen))
        throw std::runtime_error("distributed: this build has no " + chosen +
                                 " backend (WORLD_SIZE=" + std::to_string(env.worldSize) + ")");
    c10d::TCPStoreOptions storeOptions;
    storeOptions.port = static_cast<uint16_t>(env.masterPort);
    storeOptions.isServer = env.rank == 0;
    storeOptions.numWorkers = static_cast<size_t>(env.worldSize);
    storeOptions.waitWorkers = true;
    storeOptions.timeout = timeout;
    c10::intrusive_ptr<c10d::Store> store;
    try {
        store = c10::make_intrusive<c10d::TCPStore>(env.masterAddr, storeOptions);
    } catch (const std::exception& e) {
        throw std::runtime_error("distributed: rendezvous at " + env.masterAddr + ":" +
                                 std::to_string(env.masterPort) + " failed (rank " +
                                 std::to_string(env.rank) + "): " + e.what());
    }
    backendName_ = chosen;
#ifdef USE_C10D_GLOO
    if (chosen == "gloo") {
        auto options = c10d::ProcessGroupGloo::Options::create(timeout);
        if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
            options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
        else if (env.masterAddr == "localhost" || env.masterAddr.rfind("127.", 0) == 0)
            // Loopback runs (tests, one machine): the hostname may not resolve inside containers.
            options->devices.push_back(
                c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
        else
            options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
        auto b = std::make_unique<GroupBackend<c10d::ProcessGroupGloo>>();
        b->store = store;
        b->group =
            c10::make_intrusive<c10d::ProcessGroupGloo>(store, env.rank, env.worldSize, options);
        backend_ = std::move(b);
    }
#endif
#ifdef USE_C10D_NCCL
    if (chosen == "nccl") {
        auto options = NcclProcessGroup::Options::create();
        options->timeout = timeout;
        auto b = std::make_unique<GroupBackend<NcclProcessGroup>>();
        b->store = store;
        b->group = c10::make_intrusive<NcclProcessGroup>(store, env.rank, env.worldSize, options);
#ifdef COME_NCCL_BOUND_TO_DEVICE
        b->group->setBoundDeviceId(device_);
#endif
        backend_ = std::move(b);
    }
#endif
    if (!backend_) throw std::runtime_error("distributed: backend " + chosen + " unavailable");
}

void Distributed::barrier() {
    if (backend_) backend_->barrier();
}

void Distributed::allreduceSum(std::vector<torch::Tensor>& flat) {
    // One collective per bucket, issued in the same order on every rank.
    for (auto& t : flat) {
        std::vector<at::Tensor> one{t};
        backend_->allreduce(one);
    }
}

void Distributed::broadcastFromMain(const std::vector<torch::Tensor>& tensors) {
    if (!backend_) return;
    torch::NoGradGuard noGrad;
    for (const auto& t : tensors) {
        std::vector<at::Tensor> one{t.detach().contiguous()};
        backend_->broadcast(one);
        if (!one[0].is_same(t)) t.detach().copy_(one[0]);
    }
}

void Distributed::averageGradients(const std::vector<torch::Tensor>& params, size_t bucketBytes) {
    if (!backend_) return;
    torch::NoGradGuard noGrad;
    std::vector<torch::Tensor> grads;
    for (const auto& p : params) {
        if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
        grads.push_back(p.grad());
    }
    // Buckets of consecutive gradients with the same dtype and device.
    size_t i = 0;
    while (i < grads.size()) {
        size_t j = i, bytes = 0;
        std::vector<torch::Tensor> parts;
        while (j < grads.size() && grads[j].scalar_type() == grads[i].scalar_type() &&
               grads[j].device() == grads[i].device() &&
               (parts.empty() || bytes + grads[j].nbytes() <= bucketBytes)) {
            parts.push_back(grads[j].reshape({-1}));
            bytes += grads[j].nbytes();
            ++j;
        }
        std::vector<torch::Tensor> flat{torch::cat(parts)};
        allreduceSum(flat);
        flat[0].div_(static_cast<double>(worldSize_));
        int64_t offset = 0;
        for (size_t k = i; k < j; ++k) {
            const int64_t n = grads[k].numel();
            grads[k].copy_(flat[0].narrow(0, offset, n).view_as(grads[k]));
            offset += n;
        }
        i = j;
    }
}

std::vector<double> Distributed::average(const std::vector<double>& values) {
    if (!backend_ || values.empty()) return values;
    std::vector<torch::Tensor> flat{
        torch::tensor(values, torch::TensorOptions().dtype(torch::kDouble))};
    if (backendName_ == "nccl") flat[0] = flat[0].to(device_);
    allreduceSum(flat);
    auto cpu = flat[0].cpu();
    std::vector<double> out(values.size());
    for (size_t k = 0; k < values.size(); ++k)
        out[k] = cpu[static_cast<int64_t>(k)].item<double>() / worldSize_;
    return out;
}

}  // namespace come::train
