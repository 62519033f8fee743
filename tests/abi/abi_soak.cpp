// Soak of the C ABI: one shared model, several threads each starting many jobs at once, polling
// them with short timed waits, cancelling some (from the progress callback or from outside),
// freeing some while they run (some from another thread than the one that started them). Checks:
// no crash, no deadlock (a watchdog), RSS bounded across rounds, every completed clip
// byte-identical to a single-threaded run. Then hostile use of the entry points abi_host.c does
// not cover. Drives the library only through come.h.
// Usage: abi_soak MODEL_DIR SCRATCH_DIR   (exit 0 when every check passes)
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "abi_check.hpp"
#include "come/come.h"

using come_abi_test::expectError;
using come_abi_test::failures;
using come_abi_test::runJob;

namespace {

// With the tiny random model 40 jobs take about 0.2 s on 2 cores, so the soak runs 1,000 jobs in
// a few seconds; the watchdog turns a deadlock into a failure long before ctest's timeout.
constexpr int kThreads = 4;
constexpr int kJobsPerRound = 40;
constexpr int kWarmUpRounds = 2;
constexpr int kMeasuredRounds = 23;
constexpr auto kWatchdog = std::chrono::seconds(120);
// RSS growth allowed after the warm-up (allocator arenas and LibTorch's caches settle there;
// about 1 MB of drift is normal). Leaking the clip of every job that finished (some 200 clips of
// over 50 KB) would exceed it.
constexpr double kMaxRssGrowthMb = 8.0;

// Fails the whole run (exit 3) if it is still going after `limit`: a deadlock anywhere.
class Watchdog {
  public:
    explicit Watchdog(std::chrono::seconds limit)
        : thread_([this, limit] {
              std::unique_lock<std::mutex> lock(mutex_);
              if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
                  std::fprintf(stderr, "FAILED: watchdog: still in '%s' after %lld s (deadlock?)\n",
                               phase_.load(), static_cast<long long>(limit.count()));
                  std::_Exit(3);
              }
          }) {}
    ~Watchdog() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            done_ = true;
        }
        done_cv_.notify_all();
        thread_.join();
    }
    void phase(const char* name) { phase_.store(name); }

  private:
    std::mutex mutex_;
    std::condition_variable done_cv_;
    bool done_ = false;
    std::atomic<const char*> phase_{"start"};
    std::thread thread_;
};

double rssMb() {
    std::ifstream statm("/proc/self/statm");
    long pages = 0, resident = 0;
    statm >> pages >> resident;
    return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) /
           (1024.0 * 1024.0);
}

// Short clips and few steps, every sampler: the model is tiny, so this is mostly thread traffic.
struct Spec {
    const char* prompt;
    uint64_t seed;
    float seconds;
    int32_t steps;
    int32_t sampler;
    float cfg;
};

const std::vector<Spec>& specs() {
    static const std::vector<Spec> all = {
        {"a person walks forward", 101, 2.0f, 4, COME_SAMPLER_DPMPP_SDE, 2.5f},
        {"someone jumps in place", 102, 2.4f, 3, COME_SAMPLER_DPMPP_ODE, 1.0f},
        {"a man waves with his right hand", 103, 3.0f, 5, COME_SAMPLER_DDIM, 4.0f},
        {"a person turns left and sits down", 104, 2.0f, 6, COME_SAMPLER_DDPM, 0.0f},
        {"a woman dances happily", 105, 3.6f, 4, COME_SAMPLER_DPMPP_SDE, 7.5f},
        {"a person kicks with the left leg", 106, 2.8f, 3, COME_SAMPLER_DDIM, 2.0f},
    };
    return all;
}

come_generate_params defaults() {
    come_generate_params p;
    CHECK(come_generate_params_init(&p, sizeof p) == COME_OK, "init: %s", come_last_error());
    return p;
}

come_generate_params paramsFor(const Spec& s) {
    come_generate_params p = defaults();
    p.prompt = s.prompt;
    p.seed = s.seed;
    p.seconds = s.seconds;
    p.steps = s.steps;
    p.sampler = s.sampler;
    p.cfg_scale = s.cfg;
    return p;
}

std::vector<float> features(const come_clip* clip) {
    const int64_t n = come_clip_copy_features(clip, nullptr, 0);
    CHECK(n > 0, "copy_features size: %lld (%s)", static_cast<long long>(n), come_last_error());
    if (n <= 0) return {};
    std::vector<float> out(static_cast<size_t>(n));
    CHECK(come_clip_copy_features(clip, out.data(), n) == n, "copy_features");
    return out;
}

std::vector<float> generateOnce(come_model* model, const Spec& s) {
    come_clip* clip = runJob(model, paramsFor(s));
    if (!clip) return {};
    std::vector<float> out = features(clip);
    come_clip_free(clip);
    return out;
}

// The joints (frames x 22 x 3) of one job's clip.
std::vector<float> jointsOf(come_model* model, const come_generate_params& p) {
    come_clip* clip = runJob(model, p);
    if (!clip) return {};
    const int64_t n = come_clip_copy_joints(clip, nullptr, 0);
    std::vector<float> out(static_cast<size_t>(std::max<int64_t>(n, 0)));
    CHECK(n > 0 && come_clip_copy_joints(clip, out.data(), n) == n, "copy_joints");
    come_clip_free(clip);
    return out;
}

bool sameBytes(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// What the progress callback of one job sees; owned by whoever frees the job (the callback may run
// until come_job_free returns).
struct Callback {
    int32_t cancelAt = -1;  // return 0 at this step (-1: never)
    int32_t expectedSteps = 0;
    std::atomic<int32_t> lastStep{-1};
    std::atomic<bool> wrong{false};
};

int32_t onProgress(int32_t step, int32_t steps, void* userData) {
    auto* cb = static_cast<Callback*>(userData);
    // Steps arrive once each, in order, 0 (before the first) .. steps.
    if (steps != cb->expectedSteps || step != cb->lastStep.load() + 1) cb->wrong = true;
    cb->lastStep = step;
    return step == cb->cancelAt ? 0 : 1;
}

// A started job whose owner gave it away.
struct Orphan {
    come_job* job;
    std::unique_ptr<Callback> callback;
};

class Soak {
  public:
    Soak(come_model* model, const std::vector<std::vector<float>>& reference)
        : model_(model), reference_(reference) {}

    void round(uint32_t seed) {
        std::vector<std::thread> threads;
        for (int t = 0; t < kThreads; ++t)
            threads.emplace_back([this, seed, t] { worker(seed * 131 + t); });
        for (auto& t : threads) t.join();
        std::lock_guard<std::mutex> lock(orphansMutex_);
        for (auto& o : orphans_) come_job_free(o.job);
        orphans_.clear();
    }

    int completed() const { return completed_.load(); }
    int cancelled() const { return cancelled_.load(); }
    int freedRunning() const { return freedRunning_.load(); }

  private:
    // Takes the next job any thread gave away, frees it (usually still running).
    void freeAnOrphan() {
        Orphan o{nullptr, nullptr};
        {
            std::lock_guard<std::mutex> lock(orphansMutex_);
            if (orphans_.empty()) return;
            o = std::move(orphans_.front());
            orphans_.pop_front();
        }
        if (come_job_wait(o.job, 0) == COME_PENDING) ++freedRunning_;
        come_job_free(o.job);
    }

    // Polls with 1-5 ms waits; progress stays in [0, 1] and never goes back.
    come_status waitPolling(come_job* job, std::mt19937& rng) {
        float last = 0.0f;
        for (;;) {
            const come_status s = come_job_wait(job, static_cast<int32_t>(1 + rng() % 5));
            if (s != COME_PENDING) return s;
            const float p = come_job_progress(job);
            CHECK(p >= last && p <= 1.0f, "progress %f after %f", p, last);
            last = p;
        }
    }

    void expectReference(come_job* job, size_t spec, bool freeJobFirst) {
        come_clip* clip = nullptr;
        CHECK(come_job_take_clip(job, &clip) == COME_OK, "take: %s", come_last_error());
        come_clip* again = nullptr;
        expectError(come_job_take_clip(job, &again), COME_ERR_ARG, "second take_clip");
        if (freeJobFirst) come_job_free(job);  // the clip outlives its job
        if (clip) {
            CHECK(sameBytes(features(clip), reference_[spec]),
                  "spec %zu: a concurrent clip differs from the single-threaded run", spec);
            come_clip_free(clip);
        }
        if (!freeJobFirst) come_job_free(job);
        ++completed_;
    }

    void worker(uint32_t seed) {
        std::mt19937 rng(seed);
        for (int i = 0; i < kJobsPerRound / kThreads; ++i) {
            freeAnOrphan();
            const size_t spec = rng() % specs().size();
            auto callback = std::make_unique<Callback>();
            callback->expectedSteps = specs()[spec].steps;
            const int action = static_cast<int>(rng() % 10);
            if (action == 2 || action == 3)
                callback->cancelAt = static_cast<int32_t>(rng() % (specs()[spec].steps + 1));
            come_generate_params p = paramsFor(specs()[spec]);
            p.progress = onProgress;
            p.user_data = callback.get();
            come_job* job = nullptr;
            CHECK(come_job_start(model_, &p, &job) == COME_OK, "start: %s", come_last_error());
            if (!job) continue;
            const auto pause = std::chrono::microseconds(rng() % 3000);
            switch (action) {
                case 0:
                case 1: {  // run to the end
                    CHECK(waitPolling(job, rng) == COME_OK, "wait: %s", come_last_error());
                    CHECK(callback->lastStep == specs()[spec].steps, "last step %d",
                          callback->lastStep.load());
                    expectReference(job, spec, action == 1);
                    break;
                }
                case 2:
                case 3: {  // the callback cancels at a random step (at the last one: too late)
                    const come_status s = waitPolling(job, rng);
                    if (callback->cancelAt < specs()[spec].steps) {
                        CHECK(s == COME_ERR_CANCELLED, "cancelled at step %d: %d",
                              callback->cancelAt, s);
                        CHECK(callback->lastStep == callback->cancelAt, "ran past the cancel");
                        come_clip* none = nullptr;
                        expectError(come_job_take_clip(job, &none), COME_ERR_ARG,
                                    "take_clip after cancel");
                        come_job_free(job);
                        ++cancelled_;
                    } else {
                        CHECK(s == COME_OK, "cancel at the last step: %d", s);
                        expectReference(job, spec, false);
                    }
                    break;
                }
                case 4: {  // cancelled from outside after a moment
                    std::this_thread::sleep_for(pause);
                    come_job_cancel(job);
                    const come_status s = waitPolling(job, rng);
                    CHECK(s == COME_ERR_CANCELLED || s == COME_OK, "after cancel: %d", s);
                    if (s == COME_OK) {
                        expectReference(job, spec, false);
                    } else {
                        come_job_free(job);
                        ++cancelled_;
                    }
                    break;
                }
                case 5:
                case 6: {  // freed while (probably) running
                    std::this_thread::sleep_for(pause);
                    if (come_job_wait(job, 0) == COME_PENDING) ++freedRunning_;
                    come_job_free(job);
                    break;
                }
                case 7: {  // finished but never taken: the clip goes with the job
                    CHECK(waitPolling(job, rng) == COME_OK, "wait: %s", come_last_error());
                    come_job_free(job);
                    break;
                }
                default: {  // given to whichever thread frees it
                    std::lock_guard<std::mutex> lock(orphansMutex_);
                    orphans_.push_back({job, std::move(callback)});
                    break;
                }
            }
            if (callback) CHECK(!callback->wrong, "progress callback saw steps out of order");
        }
    }

    come_model* model_;
    const std::vector<std::vector<float>>& reference_;
    std::mutex orphansMutex_;
    std::deque<Orphan> orphans_;
    std::atomic<int> completed_{0}, cancelled_{0}, freedRunning_{0};
};

// The callback's own job, for re-entrant calls from the worker thread.
struct Reentrant {
    std::atomic<come_job*> job{nullptr};
    std::atomic<int> calls{0};
    std::atomic<int> refused{0};
    std::atomic<bool> messages{true};
};

int32_t reenter(int32_t step, int32_t steps, void* userData) {
    auto* r = static_cast<Reentrant*>(userData);
    come_job* job = nullptr;
    while (!(job = r->job.load())) std::this_thread::yield();  // come_job_start has not returned
    if (step != 1) return 1;
    ++r->calls;
    // Waiting for itself or freeing itself would join the worker from the worker: refused.
    if (come_job_wait(job, -1) == COME_ERR_ARG) ++r->refused;
    if (come_last_error()[0] == '\0') r->messages = false;
    come_job_free(job);
    if (come_last_error()[0] == '\0')
        r->messages = false;
    else
        ++r->refused;
    // Non-blocking calls are fine from here (and the cancel takes effect).
    come_job_cancel(job);
    if (come_job_progress(job) < 0.0f) r->messages = false;
    return 1;
}

void hostileJobs(come_model* model) {
    come_job* job = reinterpret_cast<come_job*>(1);
    come_generate_params ok = paramsFor(specs()[0]);
    expectError(come_job_start(model, &ok, nullptr), COME_ERR_ARG, "start: NULL out");
    expectError(come_job_start(model, nullptr, &job), COME_ERR_ARG, "start: NULL params");
    CHECK(job == nullptr, "out cleared on failure");

    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (float seconds : {-1.0f, 0.0f, 1.0f, 9.9f, 1e9f, nan, -inf}) {
        come_generate_params p = ok;
        p.seconds = seconds;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "absurd seconds");
    }
    for (float cfg : {-0.5f, 20.5f, 1e9f, nan, inf, -inf}) {
        come_generate_params p = ok;
        p.cfg_scale = cfg;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "absurd cfg_scale");
    }
    for (float scale : {-1.0f, 1e9f, nan, inf}) {
        come_generate_params p = ok;
        p.control_scale = scale;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "absurd control_scale");
    }
    for (int32_t steps :
         {0, -1, 1001, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max()}) {
        come_generate_params p = ok;
        p.steps = steps;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "absurd steps");
    }
    for (int32_t sampler : {-1, 5, std::numeric_limits<int32_t>::min()}) {  // 4: LCM (1.6)
        come_generate_params p = ok;
        p.sampler = sampler;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "unknown sampler");
    }
    for (uint32_t size : {0u, 4u, static_cast<uint32_t>(sizeof(come_generate_params) + 1),
                          std::numeric_limits<uint32_t>::max()}) {
        come_generate_params p = ok;
        p.struct_size = size;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "wrong struct_size");
    }
    {  // exactly one byte over the prompt limit
        std::string prompt(64 * 1024 + 1, 'a');
        come_generate_params p = ok;
        p.prompt = prompt.c_str();
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "prompt over the limit");
    }
    {  // trajectories: absurd frame counts, half-given arrays, NaN on a constrained frame
        std::vector<float> xyz(3 * 60, 0.0f);
        std::vector<uint8_t> mask(60, 1);
        for (int32_t frames : {-1, 197, 1000000000}) {
            come_generate_params p = ok;
            p.trajectory_xyz = xyz.data();
            p.trajectory_mask = mask.data();
            p.trajectory_frames = frames;
            expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "trajectory frames");
        }
        come_generate_params p = ok;
        p.trajectory_xyz = xyz.data();
        p.trajectory_frames = 60;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "trajectory without mask");
        p.trajectory_xyz = nullptr;
        p.trajectory_mask = mask.data();
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "mask without trajectory");
        p.trajectory_frames = 0;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "mask with 0 frames");
        xyz[3 * 17 + 1] = nan;
        p.trajectory_xyz = xyz.data();
        p.trajectory_frames = 60;
        const come_status s = come_job_start(model, &p, &job);
        CHECK(s == COME_ERR_ARG || s == COME_ERR_UNSUPPORTED, "NaN trajectory: %d", s);
        CHECK(come_last_error()[0] != '\0', "NaN trajectory: no message");
    }
    CHECK(job == nullptr, "no job from a refused start");

    // The last error is per thread: another thread's error is not seen here, and vice versa.
    expectError(come_job_wait(nullptr, 0), COME_ERR_ARG, "wait: NULL");
    std::string otherThread = "unset";
    std::thread([&] { otherThread = come_last_error(); }).join();
    CHECK(otherThread.empty(), "a fresh thread sees another thread's error: '%s'",
          otherThread.c_str());

    // Calls on a running job that need it finished; waits on a foreign pointer.
    come_generate_params slow = ok;
    slow.steps = 1000;
    CHECK(come_job_start(model, &slow, &job) == COME_OK, "start: %s", come_last_error());
    come_clip* clip = reinterpret_cast<come_clip*>(1);
    expectError(come_job_take_clip(job, &clip), COME_ERR_ARG, "take_clip while running");
    CHECK(clip == nullptr, "out cleared on failure");
    expectError(come_job_take_clip(job, nullptr), COME_ERR_ARG, "take_clip: NULL out");
    expectError(come_job_take_clip(nullptr, &clip), COME_ERR_ARG, "take_clip: NULL job");
    int foreign = 0;
    expectError(come_job_wait(reinterpret_cast<come_job*>(&foreign), 0), COME_ERR_ARG,
                "wait on a foreign pointer");
    CHECK(come_job_progress(nullptr) == -1.0f && come_last_error()[0] != '\0', "progress(NULL)");
    come_job_cancel(nullptr);
    CHECK(come_last_error()[0] != '\0', "cancel(NULL) leaves no message");
    come_job_free(job);  // 1000 steps: freed long before the end
    come_job_free(job);  // twice: ignored
    come_job_cancel(job);
    CHECK(come_job_progress(job) == -1.0f, "progress of a freed job");

    // Re-entrant calls from the job's own progress callback.
    Reentrant r;
    come_generate_params p = ok;
    p.progress = reenter;
    p.user_data = &r;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
    r.job = job;
    CHECK(come_job_wait(job, -1) == COME_ERR_CANCELLED, "re-entrant job: %s", come_last_error());
    CHECK(r.calls == 1 && r.refused == 2, "wait/free from the callback: %d of %d refused",
          r.refused.load(), 2 * r.calls.load());
    CHECK(r.messages, "re-entrant calls left no message");
    come_job_free(job);
}

// Trajectory mask values: COME_TRAJECTORY_EXACT (and any other non-zero value but GUIDE) puts
// the pelvis on every constrained point; COME_TRAJECTORY_GUIDE only steers, and the random
// model's own path misses.
void trajectoryFit(come_model* model) {
    const int frames = 40;  // 2 s
    std::vector<float> xyz;
    for (int f = 0; f < frames; ++f) {
        xyz.push_back(f == 0 ? 0.0f : 0.4f * std::sin(0.1f * float(f)));
        xyz.push_back(0.9f);
        xyz.push_back(0.03f * float(f));
    }
    std::vector<uint8_t> mask(frames, COME_TRAJECTORY_EXACT);
    come_generate_params p = defaults();
    p.prompt = "a person walks forward";
    p.seconds = 2.0f;
    p.steps = 3;
    p.seed = 17;
    p.trajectory_xyz = xyz.data();
    p.trajectory_mask = mask.data();
    p.trajectory_frames = frames;
    const auto pelvisError = [&](const std::vector<float>& joints) {
        if (joints.size() != size_t(frames) * 66) return 1e9f;
        float worst = 0.0f;
        for (int f = 0; f < frames; ++f)
            for (int k : {0, 2})  // the fit meets x and z; heights are the motion's own
                worst =
                    std::max(worst, std::abs(joints[size_t(f) * 66 + k] - xyz[size_t(3 * f + k)]));
        return worst;
    };
    const auto exact = jointsOf(model, p);
    CHECK(pelvisError(exact) < 1e-4f, "exact: pelvis off the path by %.4f m", pelvisError(exact));
    std::fill(mask.begin(), mask.end(), uint8_t{255});
    CHECK(sameBytes(jointsOf(model, p), exact), "mask value 255 is not treated as exact");
    std::fill(mask.begin(), mask.end(), uint8_t{COME_TRAJECTORY_GUIDE});
    const float guided = pelvisError(jointsOf(model, p));
    CHECK(guided > 0.01f, "guide only: the pelvis is off by only %.4f m", guided);
}

void hostileClips(come_model* model, const std::filesystem::path& scratch) {
    come_clip* clip = reinterpret_cast<come_clip*>(1);
    expectError(come_clip_load_features(nullptr, &clip), COME_ERR_ARG, "load: NULL path");
    CHECK(clip == nullptr, "out cleared on failure");
    expectError(come_clip_load_features("x.npy", nullptr), COME_ERR_ARG, "load: NULL out");
    expectError(come_clip_load_features("/nonexistent/clip.npy", &clip), COME_ERR_IO,
                "load: missing file");
    expectError(come_clip_load_features(scratch.c_str(), &clip), COME_ERR_IO, "load: a folder");
    {  // an .npy whose header promises 10^9 frames over a 100-byte body
        const std::string header =
            "{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000, 263), }";
        std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
        bytes += static_cast<char>(header.size() + 1);
        bytes += '\0';
        bytes += header + "\n" + std::string(100, '\0');
        std::ofstream(scratch / "huge.npy", std::ios::binary) << bytes;
        expectError(come_clip_load_features((scratch / "huge.npy").c_str(), &clip), COME_ERR_IO,
                    "load: huge shape, short body");
        std::ofstream(scratch / "text.npy") << "not a numpy file";
        expectError(come_clip_load_features((scratch / "text.npy").c_str(), &clip), COME_ERR_IO,
                    "load: not an npy");
    }
    std::string longPath(5000, 'a');
    expectError(come_clip_load_features(longPath.c_str(), &clip), COME_ERR_ARG, "load: long path");

    CHECK(come_clip_fps(nullptr) == -1.0f && come_last_error()[0] != '\0', "fps(NULL)");
    expectError(come_clip_copy_joints(nullptr, nullptr, 0), COME_ERR_ARG, "copy_joints(NULL)");
    expectError(come_clip_copy_features(nullptr, nullptr, 0), COME_ERR_ARG, "copy_features(NULL)");
    come_clip_free(nullptr);

    // A real clip: undersized and negative capacities are refused, not overrun.
    const come_generate_params p = paramsFor(specs()[1]);
    come_job* job = nullptr;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
    CHECK(come_job_wait(job, -1) == COME_OK, "wait: %s", come_last_error());
    CHECK(come_job_take_clip(job, &clip) == COME_OK, "take: %s", come_last_error());
    come_job_free(job);
    const int64_t joints = come_clip_copy_joints(clip, nullptr, 0);
    CHECK(joints == int64_t{come_clip_frames(clip)} * 22 * 3, "joints %lld",
          static_cast<long long>(joints));
    std::vector<float> buffer(static_cast<size_t>(joints) + 1, 7.0f);
    for (int64_t capacity :
         {int64_t{-1}, int64_t{0}, joints - 1, std::numeric_limits<int64_t>::min()}) {
        expectError(come_clip_copy_joints(clip, buffer.data(), capacity), COME_ERR_ARG,
                    "copy_joints: small capacity");
        expectError(come_clip_copy_features(clip, buffer.data(), capacity), COME_ERR_ARG,
                    "copy_features: small capacity");
    }
    CHECK(buffer[0] == 7.0f, "a refused copy wrote into the buffer");

    // Retargeting and export with bad arguments.
    come_animation* animation = reinterpret_cast<come_animation*>(1);
    come_retarget_params rp = come_retarget_default_params();
    expectError(come_clip_retarget(nullptr, nullptr, &rp, &animation), COME_ERR_ARG,
                "retarget: NULL clip");
    CHECK(animation == nullptr, "out cleared on failure");
    expectError(come_clip_retarget(clip, nullptr, &rp, nullptr), COME_ERR_ARG,
                "retarget: NULL out");
    for (int32_t fps : {0, -30, 25, std::numeric_limits<int32_t>::max()}) {
        come_retarget_params bad = rp;
        bad.fps = fps;
        expectError(come_clip_retarget(clip, nullptr, &bad, &animation), COME_ERR_ARG,
                    "retarget: fps");
    }
    for (uint32_t size : {0u, 3u, static_cast<uint32_t>(sizeof(come_retarget_params) + 4)}) {
        come_retarget_params bad = rp;
        bad.struct_size = size;
        expectError(come_clip_retarget(clip, nullptr, &bad, &animation), COME_ERR_ARG,
                    "retarget: struct_size");
        expectError(come_clip_export(clip, nullptr, &bad, (scratch / "bad.bvh").c_str()),
                    COME_ERR_ARG, "export: struct_size");
    }
    int foreign = 0;
    expectError(
        come_clip_retarget(clip, reinterpret_cast<come_character*>(&foreign), &rp, &animation),
        COME_ERR_ARG, "retarget: foreign character");
    expectError(come_clip_export(nullptr, nullptr, &rp, (scratch / "a.glb").c_str()), COME_ERR_ARG,
                "export: NULL clip");
    expectError(come_clip_export(clip, nullptr, &rp, nullptr), COME_ERR_ARG, "export: NULL path");
    expectError(come_clip_export(clip, nullptr, &rp, ""), COME_ERR_ARG, "export: empty path");
    expectError(come_clip_export(clip, nullptr, &rp, (scratch / "no/such/dir.bvh\xff").c_str()),
                COME_ERR_ARG, "export: non-UTF-8 path");
    CHECK(!std::filesystem::exists(scratch / "bad.bvh"), "a refused export wrote a file");

    expectError(come_animation_frames(nullptr), COME_ERR_ARG, "animation_frames(NULL)");
    expectError(come_animation_bone_count(nullptr), COME_ERR_ARG, "animation_bone_count(NULL)");
    CHECK(come_animation_fps(nullptr) == -1.0f, "animation_fps(NULL)");
    expectError(come_animation_copy_rotations(nullptr, nullptr, 0), COME_ERR_ARG,
                "copy_rotations(NULL)");
    expectError(come_animation_copy_root_translation(nullptr, nullptr, 0), COME_ERR_ARG,
                "copy_root_translation(NULL)");
    come_animation_free(nullptr);
    // NULL params mean the defaults; small capacities are refused.
    CHECK(come_clip_retarget(clip, nullptr, nullptr, &animation) == COME_OK, "retarget: %s",
          come_last_error());
    const int64_t rotations = come_animation_copy_rotations(animation, nullptr, 0);
    CHECK(rotations > 0, "rotations");
    expectError(come_animation_copy_rotations(animation, buffer.data(), -5), COME_ERR_ARG,
                "copy_rotations: negative capacity");
    expectError(come_animation_copy_root_translation(animation, buffer.data(), 2), COME_ERR_ARG,
                "copy_root_translation: small capacity");
    come_animation_free(animation);
    come_animation_free(animation);  // twice: ignored
    expectError(come_animation_frames(animation), COME_ERR_ARG, "freed animation");

    come_clip_free(clip);
    come_clip_free(clip);  // twice: ignored
    expectError(come_clip_frames(clip), COME_ERR_ARG, "freed clip");
    expectError(come_clip_copy_features(clip, nullptr, 0), COME_ERR_ARG, "freed clip");
}

// come_clip_load (1.2): motion files refused with the file named, a BVH written by
// come_clip_export read back, and .npy paths going the way come_clip_load_features goes.
void clipFiles(come_model* model, const std::filesystem::path& scratch) {
    come_clip* clip = reinterpret_cast<come_clip*>(1);
    expectError(come_clip_load(nullptr, nullptr, &clip), COME_ERR_ARG, "clip_load: NULL path");
    CHECK(clip == nullptr, "out cleared on failure");
    expectError(come_clip_load("a.bvh", nullptr, nullptr), COME_ERR_ARG, "clip_load: NULL out");
    expectError(come_clip_load("/nonexistent/take.bvh", nullptr, &clip), COME_ERR_IO,
                "clip_load: missing");
    expectError(come_clip_load("/nonexistent/clip.npy", nullptr, &clip), COME_ERR_IO,
                "clip_load: missing npy");
    std::ofstream(scratch / "broken.bvh") << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n";
    expectError(come_clip_load((scratch / "broken.bvh").c_str(), nullptr, &clip), COME_ERR_ARG,
                "clip_load: malformed BVH");
    CHECK(std::string(come_last_error()).find("broken.bvh") != std::string::npos,
          "the error names the file: %s", come_last_error());
    std::ofstream(scratch / "garbage.glb", std::ios::binary) << "glTF\x02garbage";
    expectError(come_clip_load((scratch / "garbage.glb").c_str(), nullptr, &clip), COME_ERR_ARG,
                "clip_load: garbage GLB");

    come_clip* generated = runJob(model, paramsFor(specs()[1]));
    const std::string bvh = (scratch / "exported.bvh").string();
    const come_retarget_params_v1 r = come_retarget_default_params();
    CHECK(come_clip_export(generated, nullptr, &r, bvh.c_str()) == COME_OK, "export: %s",
          come_last_error());
    CHECK(come_clip_load(bvh.c_str(), nullptr, &clip) == COME_OK, "clip_load: %s",
          come_last_error());
    // 30 fps back to 20, then HumanML3D processing keeps all but the last frame.
    const int32_t frames = come_clip_frames(generated), back = come_clip_frames(clip);
    CHECK(back >= frames - 2 && back <= frames - 1, "frames %d, read back %d", frames, back);
    CHECK(come_clip_fps(clip) == 20.0f, "fps %g", come_clip_fps(clip));
    come_clip_free(clip);
    come_clip_free(generated);
}

void hostileCharacters(const std::filesystem::path& scratch) {
    come_character* character = reinterpret_cast<come_character*>(1);
    expectError(come_character_load(nullptr, nullptr, &character), COME_ERR_ARG,
                "character_load: NULL path");
    CHECK(character == nullptr, "out cleared on failure");
    expectError(come_character_load("a.glb", nullptr, nullptr), COME_ERR_ARG,
                "character_load: NULL out");
    std::ofstream(scratch / "garbage.glb", std::ios::binary) << "glTF\x02garbage";
    expectError(come_character_load((scratch / "garbage.glb").c_str(), nullptr, &character),
                COME_ERR_IO, "character_load: garbage");
    expectError(come_character_load("/nonexistent.fbx", nullptr, &character), COME_ERR_IO,
                "character_load: missing");

    const char* names[] = {"Hips", "Spine", "Head"};
    const int32_t parents[] = {-1, 0, 1};
    float trs[30] = {};
    for (int b = 0; b < 3; ++b) {
        trs[10 * b + 1] = b == 0 ? 1.0f : 0.2f;  // up the Y axis
        trs[10 * b + 6] = 1.0f;                  // identity rotation (w)
        trs[10 * b + 7] = trs[10 * b + 8] = trs[10 * b + 9] = 1.0f;
    }
    for (int32_t count : {0, -1, 1025, 1000000000, std::numeric_limits<int32_t>::min()})
        expectError(come_character_create(count, names, parents, trs, nullptr, &character),
                    COME_ERR_ARG, "character_create: bone count");
    expectError(come_character_create(3, nullptr, parents, trs, nullptr, &character), COME_ERR_ARG,
                "character_create: NULL names");
    expectError(come_character_create(3, names, nullptr, trs, nullptr, &character), COME_ERR_ARG,
                "character_create: NULL parents");
    expectError(come_character_create(3, names, parents, nullptr, nullptr, &character),
                COME_ERR_ARG, "character_create: NULL transforms");
    expectError(come_character_create(3, names, parents, trs, nullptr, nullptr), COME_ERR_ARG,
                "character_create: NULL out");
    const char* withNull[] = {"Hips", nullptr, "Head"};
    expectError(come_character_create(3, withNull, parents, trs, nullptr, &character), COME_ERR_ARG,
                "character_create: a NULL name");
    for (const auto& bad : {std::vector<int32_t>{-1, 0, 5}, std::vector<int32_t>{-1, 2, 1},
                            std::vector<int32_t>{0, 0, 1}, std::vector<int32_t>{-1, 0, -7}}) {
        const come_status s = come_character_create(3, names, bad.data(), trs, nullptr, &character);
        CHECK(s < 0 && come_last_error()[0] != '\0', "character_create: bad parents: %d", s);
    }
    float nanTrs[30];
    std::memcpy(nanTrs, trs, sizeof trs);
    nanTrs[14] = std::numeric_limits<float>::quiet_NaN();
    expectError(come_character_create(3, names, parents, nanTrs, nullptr, &character), COME_ERR_ARG,
                "character_create: NaN");
    float zeroRotation[30];
    std::memcpy(zeroRotation, trs, sizeof trs);
    zeroRotation[16] = 0.0f;
    expectError(come_character_create(3, names, parents, zeroRotation, nullptr, &character),
                COME_ERR_ARG, "character_create: zero quaternion");
    const char* twice[] = {"Hips", "Hips", "Head"};
    expectError(come_character_create(3, twice, parents, trs, nullptr, &character), COME_ERR_ARG,
                "character_create: duplicate names");
    // A well-formed skeleton whose bones are not recognised, or a map file that is not there.
    expectError(come_character_create(3, names, parents, trs, nullptr, &character), COME_ERR_ARG,
                "character_create: unmappable bones");
    CHECK(std::strstr(come_last_error(), "l_hip") != nullptr, "message: %s", come_last_error());
    expectError(come_character_create(3, names, parents, trs, "/nonexistent/map.json", &character),
                COME_ERR_IO, "character_create: missing joint map");
    expectError(come_character_bone_count(nullptr), COME_ERR_ARG, "bone_count(NULL)");
    come_character_free(nullptr);
    CHECK(character == nullptr, "no character from refused calls");
}

void hostileLibrary(const char* modelDir) {
    expectError(come_set_num_threads(1000000), COME_ERR_ARG, "absurd thread count");
    come_model* model = reinterpret_cast<come_model*>(1);
    expectError(come_model_load(modelDir, nullptr), COME_ERR_ARG, "model_load: NULL out");
    std::string longDir(5000, 'm');
    expectError(come_model_load(longDir.c_str(), &model), COME_ERR_ARG, "model_load: long path");
    CHECK(model == nullptr, "out cleared on failure");
    expectError(come_model_has_controlnet(nullptr), COME_ERR_ARG, "has_controlnet(NULL)");
    char words[8];
    expectError(come_model_unknown_words(nullptr, "a", words, 8), COME_ERR_ARG,
                "unknown_words: NULL model");
    CHECK(std::strcmp(come_version_string(), "") != 0, "version string");
}

void hostileModelQueries(come_model* model) {
    expectError(come_model_unknown_words(model, nullptr, nullptr, 0), COME_ERR_ARG,
                "unknown_words: NULL prompt");
    std::string huge(100 * 1024, 'z');
    expectError(come_model_unknown_words(model, huge.c_str(), nullptr, 0), COME_ERR_ARG,
                "unknown_words: 100 KB prompt");
    // A size query (NULL / 0 / negative capacity) writes nothing and says what is needed.
    char words[4] = {'x', 'x', 'x', 'x'};
    const int64_t needed = come_model_unknown_words(model, "a zorbling flimflam", nullptr, 0);
    CHECK(needed > 4, "needed %lld", static_cast<long long>(needed));
    CHECK(come_model_unknown_words(model, "a zorbling flimflam", words, -3) == needed,
          "negative capacity");
    CHECK(words[0] == 'x', "negative capacity wrote");
    CHECK(come_model_unknown_words(model, "a zorbling flimflam", words, 4) == needed &&
              words[3] == '\0',
          "truncated copy is NUL terminated");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: abi_soak MODEL_DIR SCRATCH_DIR\n");
        return 2;
    }
    const std::filesystem::path scratch = argv[2];
    std::filesystem::remove_all(scratch);
    std::filesystem::create_directories(scratch);
    Watchdog watchdog(kWatchdog);
    const auto start = std::chrono::steady_clock::now();

    // One intra-op thread: LibTorch's parallel reductions would otherwise split sums by the thread
    // count, and exact comparison needs one summation order.
    CHECK(come_set_num_threads(1) == COME_OK, "set_num_threads: %s", come_last_error());
    come_model* model = nullptr;
    CHECK(come_model_load(argv[1], &model) == COME_OK, "model_load: %s", come_last_error());
    if (!model) return 1;

    watchdog.phase("reference runs");
    std::vector<std::vector<float>> reference;
    for (const auto& s : specs()) reference.push_back(generateOnce(model, s));
    CHECK(sameBytes(generateOnce(model, specs()[0]), reference[0]), "a rerun differs");

    watchdog.phase("hostile use");
    hostileLibrary(argv[1]);
    hostileModelQueries(model);
    hostileJobs(model);
    hostileClips(model, scratch);
    clipFiles(model, scratch);
    hostileCharacters(scratch);
    trajectoryFit(model);

    watchdog.phase("soak");
    Soak soak(model, reference);
    for (int r = 0; r < kWarmUpRounds; ++r) soak.round(static_cast<uint32_t>(r + 1));
    const double base = rssMb();
    double peak = base;
    for (int r = 0; r < kMeasuredRounds; ++r) {
        soak.round(static_cast<uint32_t>(kWarmUpRounds + r + 1));
        peak = std::max(peak, rssMb());
    }
#if defined(__SANITIZE_ADDRESS__)
    // ASan keeps freed blocks in quarantine (256 MB by default), so RSS grows by design there;
    // LeakSanitizer checks for leaks when the process exits instead.
    std::printf("[ soak     ] RSS bound not checked under AddressSanitizer (LeakSanitizer is)\n");
#else
    CHECK(peak - base < kMaxRssGrowthMb, "RSS grew by %.1f MB over %d rounds (limit %.1f MB)",
          peak - base, kMeasuredRounds, kMaxRssGrowthMb);
#endif

    // Freeing the model while its jobs run: they keep it alive and finish with the same clips.
    watchdog.phase("model freed under running jobs");
    std::vector<come_job*> jobs;
    for (const auto& s : specs()) {
        const come_generate_params p = paramsFor(s);
        come_job* job = nullptr;
        CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
        jobs.push_back(job);
    }
    come_model_free(model);
    expectError(come_model_has_controlnet(model), COME_ERR_ARG, "freed model");
    for (size_t i = 0; i < jobs.size(); ++i) {
        if (!jobs[i]) continue;
        CHECK(come_job_wait(jobs[i], -1) == COME_OK, "wait: %s", come_last_error());
        come_clip* clip = nullptr;
        CHECK(come_job_take_clip(jobs[i], &clip) == COME_OK, "take: %s", come_last_error());
        come_job_free(jobs[i]);
        CHECK(clip && sameBytes(features(clip), reference[i]), "clip %zu after the model's free",
              i);
        come_clip_free(clip);
    }

    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "[ soak     ] %d threads, %d jobs: %d completed and identical, %d cancelled, %d freed "
        "while running; RSS %.1f -> peak %.1f MB; %.1f s\n",
        kThreads, (kWarmUpRounds + kMeasuredRounds) * kJobsPerRound, soak.completed(),
        soak.cancelled(), soak.freedRunning(), base, peak, seconds);
    if (failures)
        std::fprintf(stderr, "%d check(s) failed\n", failures.load());
    else
        std::printf("abi_soak: all checks passed\n");
    return failures ? 1 : 0;
}
