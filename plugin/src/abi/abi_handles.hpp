#pragma once
// What the opaque C handles hold.
#include <memory>
#include <mutex>
#include <string>
#include <unordered_set>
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
    come::JointClip joints;
    float fps = come::kFps;
};

struct come_job {
    std::shared_ptr<const come::Generator> generator;  // keeps the model alive while running
    std::vector<come::GeneratedClip> result;           // written by the worker before it finishes
    bool taken = false;
    std::unique_ptr<come::Job> job;  // last: destroyed (joined) first
};

namespace come::abi {

// Live handles of one type. Every handle the library gives out is registered until it is freed,
// so NULL, foreign and already-freed handles are refused with an error instead of being touched
// (an address the allocator has reused for a new handle of the same type cannot be told apart).
template <typename T>
class HandleRegistry {
  public:
    static HandleRegistry& instance() {
        static HandleRegistry* registry = new HandleRegistry;  // never destroyed: safe at exit
        return *registry;
    }
    T* add(std::unique_ptr<T> handle) {
        std::lock_guard<std::mutex> lock(mutex_);
        T* raw = handle.release();
        live_.insert(raw);
        return raw;
    }
    T& get(const T* handle, const char* what) {
        if (!handle) throw AbiError(COME_ERR_ARG, std::string(what) + " is NULL");
        std::lock_guard<std::mutex> lock(mutex_);
        if (!live_.count(const_cast<T*>(handle)))
            throw AbiError(COME_ERR_ARG,
                           std::string(what) + " is not a live handle (freed twice?)");
        return *const_cast<T*>(handle);
    }
    bool contains(const T* handle) {
        std::lock_guard<std::mutex> lock(mutex_);
        return handle && live_.count(const_cast<T*>(handle));
    }
    // Unregisters and returns ownership; nullptr for NULL or unknown handles.
    std::unique_ptr<T> remove(T* handle) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!handle || !live_.erase(handle)) return nullptr;
        return std::unique_ptr<T>(handle);
    }

  private:
    std::mutex mutex_;
    std::unordered_set<T*> live_;
};

template <typename T>
T& live(const T* handle, const char* what) {
    return HandleRegistry<T>::instance().get(handle, what);
}

}  // namespace come::abi
