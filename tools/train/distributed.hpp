#pragma once
// Data-parallel training through torch.distributed's c10d: a TCPStore rendezvous and a Gloo
// (CPU) or NCCL (CUDA builds) process group, configured from torchrun's environment variables
// RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT (and LOCAL_RANK). Without them (or WORLD_SIZE=1)
// everything here is a no-op for a single process.
#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace come::train {

struct DistributedEnv {
    int rank = 0;
    int worldSize = 1;
    int localRank = 0;
    std::string masterAddr = "127.0.0.1";
    int masterPort = 29500;

    bool enabled() const { return worldSize > 1; }
    // Reads the variables above; malformed or inconsistent values are errors naming the
    // variable. Absent RANK and WORLD_SIZE mean a single process.
    static DistributedEnv fromEnvironment();
};

// Whether this build has a given c10d backend ("gloo", "nccl").
bool hasDistributedBackend(const std::string& name);

class Distributed {
  public:
    // A single process: every collective returns its input.
    Distributed();
    // Joins the process group described by `env` (blocks until every rank has joined or
    // `timeout` passes). `backend`: "auto" (NCCL for CUDA devices when built with it, else
    // Gloo), "gloo" or "nccl".
    Distributed(const DistributedEnv& env, const std::string& backend, const torch::Device& device,
                std::chrono::milliseconds timeout = std::chrono::seconds(120));
    ~Distributed();
    Distributed(const Distributed&) = delete;
    Distributed& operator=(const Distributed&) = delete;

    int rank() const { return rank_; }
    int worldSize() const { return worldSize_; }
    bool isMain() const { return rank_ == 0; }
    const std::string& backendName() const { return backendName_; }

    // Overwrites `tensors` on every rank with rank 0's values (initial weights, buffers).
    void broadcastFromMain(const std::vector<torch::Tensor>& tensors);
    // Replaces every parameter's gradient by the mean over ranks. Gradients are flattened into
    // buckets of about `bucketBytes` so that there are few, large messages. A missing gradient
    // counts as zeros (every rank must send the same layout).
    void averageGradients(const std::vector<torch::Tensor>& params, size_t bucketBytes = size_t(25)
                                                                                         << 20);
    // The mean over ranks of each value (losses for the log, validation results).
    std::vector<double> average(const std::vector<double>& values);
    void barrier();

    struct Backend;  // the process group, behind an interface (types differ between versions)

  private:
    void allreduceSum(std::vector<torch::Tensor>& flat);
    int rank_ = 0;
    int worldSize_ = 1;
    std::string backendName_ = "none";
    torch::Device device_ = torch::kCPU;  // where NCCL's buffers must live
    std::unique_ptr<Backend> backend_;
};

}  // namespace come::train
