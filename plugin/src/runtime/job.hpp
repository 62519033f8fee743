#pragma once
// An asynchronous unit of work on its own thread with progress, cancellation and a timed wait.
// The C ABI's come_job wraps one; the viewer uses it directly. Cancellation is cooperative: the
// work function polls `cancelled()` (between diffusion steps) and the job never blocks a caller
// that cancels.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "diffusion/cancelled.hpp"

namespace come {

// Thrown by work that stops because its job was cancelled: the one type the sampler's loop,
// model loading and jobs share.
using Cancelled = diffusion::Cancelled;

class Job {
  public:
    class Context {
      public:
        explicit Context(Job& job) : job_(job) {}
        bool cancelled() const { return job_.cancel_.load(std::memory_order_relaxed); }
        void setProgress(float fraction) { job_.progress_.store(fraction); }

      private:
        Job& job_;
    };
    using Work = std::function<void(Context&)>;
    enum class State { kRunning, kDone, kFailed, kCancelled };

    explicit Job(Work work);
    ~Job();  // cancels and joins
    Job(const Job&) = delete;
    Job& operator=(const Job&) = delete;

    void cancel() { cancel_.store(true); }
    float progress() const { return progress_.load(); }
    // Waits up to `timeout` (negative: forever); returns the state then (kRunning on timeout).
    State wait(std::chrono::milliseconds timeout);
    State state() const;
    // The failure's exception (kFailed only).
    std::exception_ptr error() const;
    // True on the job's own thread (in its work, e.g. a progress callback), where waiting for the
    // job or destroying it would join the thread from itself.
    bool onWorkerThread() const { return worker_.load() == std::this_thread::get_id(); }

  private:
    void run(Work work);

    std::atomic<bool> cancel_{false};
    std::atomic<float> progress_{0.0f};
    std::atomic<std::thread::id> worker_{};  // set by the thread itself before the work runs
    mutable std::mutex mutex_;
    std::condition_variable finished_;
    State state_ = State::kRunning;
    std::exception_ptr error_;
    std::thread thread_;
};

}  // namespace come
