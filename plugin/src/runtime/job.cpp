#include "runtime/job.hpp"

namespace come {

Job::Job(Work work) {
    thread_ = std::thread([this, w = std::move(work)]() mutable { run(std::move(w)); });
}

Job::~Job() {
    cancel();
    if (thread_.joinable()) thread_.join();
}

void Job::run(Work work) {
    worker_.store(std::this_thread::get_id());
    State final = State::kDone;
    std::exception_ptr error;
    try {
        Context context(*this);
        work(context);
        if (cancel_.load()) final = State::kCancelled;
    } catch (const Cancelled&) {
        final = State::kCancelled;
    } catch (...) {
        final = State::kFailed;
        error = std::current_exception();
    }
    if (final == State::kDone) progress_.store(1.0f);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        state_ = final;
        error_ = error;
    }
    finished_.notify_all();
}

Job::State Job::wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto done = [this] { return state_ != State::kRunning; };
    if (timeout.count() < 0)
        finished_.wait(lock, done);
    else
        finished_.wait_for(lock, timeout, done);
    return state_;
}

Job::State Job::state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
}

std::exception_ptr Job::error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

}  // namespace come
