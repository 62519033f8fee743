#pragma once
// `--device auto|cpu|cuda|cuda:N` and `--precision float32|float16|bfloat16` of the subcommands
// that run the networks (runtime/compute_device resolves them).
#include "come/args.hpp"
#include "runtime/compute_device.hpp"

namespace come::cli {

// The options as given (defaults: auto, float32), checked at once: an unknown name is a
// UsageError, a device this build or machine lacks a come::DeviceUnavailable.
ComputeOptions computeOptions(const Args& args);
// Resolved: where the model is placed.
ComputePlacement computePlacement(const Args& args);
// A --device for training as the trainer's configuration names it: "auto" becomes "cuda" (each
// distributed rank then takes its local GPU) or "cpu"; others are checked and kept.
std::string trainingDevice(const std::string& name);

}  // namespace come::cli
