#pragma once
// What the opaque C handles hold, and the registry that hands them out.
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "abi/abi_guard.hpp"
#include "come/come.h"
#include "come/skeleton/humanml3d.hpp"
#include "runtime/generator.hpp"
#include "runtime/job.hpp"

struct come_model {
    std::shared_ptr<const come::Generator> generator;
};

struct come_clip {
    come::FeatureClip features;
    come::JointClip joints;  // jointsFromFeatures(features) turned by heading
    float heading = 0.0f;    // radians (come/skeleton/heading)
    float fps = come::kFps;
    std::vector<int> transitions;  // a composed clip's segment starts
};

struct come_job {
    std::shared_ptr<const come::Generator> generator;  // keeps the model alive while running
    std::vector<come::GeneratedClip> result;           // written by the worker before it finishes
    std::mutex takeMutex;                              // guards `taken` (takes from any thread)
    std::vector<bool> taken;
    std::unique_ptr<come::Job> job;  // last: destroyed (joined) first
};

namespace come::abi {

// Live handles of one type. Every handle the library gives out is registered until it is freed,
// so NULL, foreign and already-freed handles are refused with an error instead of being touched
// (an address the allocator has reused for a new handle of the same type cannot be told apart).
// Each call holds its own reference for its length, so a free on another thread never destroys
// an object a call is still using: the last reference destroys it.
template <typename T>
class HandleRegistry {
  public:
    static HandleRegistry& instance() {
        static HandleRegistry* registry = new HandleRegistry;  // never destroyed: safe at exit
        return *registry;
    }
    T* add(std::unique_ptr<T> handle) {
        std::shared_ptr<T> shared(std::move(handle));
        T* raw = shared.get();
        std::lock_guard<std::mutex> lock(mutex_);
        live_.emplace(raw, std::move(shared));
        return raw;
    }
    std::shared_ptr<T> get(const T* handle, const char* what) {
        if (!handle) throw AbiError(COME_ERR_ARG, std::string(what) + " is NULL");
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = live_.find(const_cast<T*>(handle));
        if (it == live_.end())
            throw AbiError(COME_ERR_ARG,
                           std::string(what) + " is not a live handle (freed twice?)");
        return it->second;
    }
    // Unregisters and returns the registry's reference; nullptr for NULL or unknown handles.
    std::shared_ptr<T> remove(T* handle) {
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = handle ? live_.find(handle) : live_.end();
        if (it == live_.end()) return nullptr;
        std::shared_ptr<T> owned = std::move(it->second);
        live_.erase(it);
        return owned;
    }

  private:
    std::mutex mutex_;
    std::unordered_map<T*, std::shared_ptr<T>> live_;
};

// The live object behind `handle`, held for the caller's call; AbiError for anything else.
template <typename T>
std::shared_ptr<T> live(const T* handle, const char* what) {
    return HandleRegistry<T>::instance().get(handle, what);
}

}  // namespace come::abi
