#pragma once
// Checks for the C ABI test programs: a failed check prints where and why and counts; the
// program's exit status says whether any failed.
#include <atomic>
#include <cstdint>
#include <cstdio>

#include "come/come.h"

namespace come_abi_test {

inline std::atomic<int> failures{0};

#define CHECK(cond, ...)                                                \
    do {                                                                \
        if (!(cond)) {                                                  \
            ++::come_abi_test::failures;                                \
            std::fprintf(stderr, "FAILED %s:%d: ", __FILE__, __LINE__); \
            std::fprintf(stderr, __VA_ARGS__);                          \
            std::fprintf(stderr, "\n");                                 \
        }                                                               \
    } while (0)

// A refused call: the expected negative status and a message on the calling thread.
inline void expectError(int64_t status, int64_t expected, const char* what) {
    CHECK(status == expected, "%s: status %lld, expected %lld (%s)", what,
          static_cast<long long>(status), static_cast<long long>(expected), come_last_error());
    CHECK(come_last_error()[0] != '\0', "%s: come_last_error() is empty", what);
}

// One job run to its end: its clip (the caller frees it), nullptr after a failed check.
inline come_clip* runJob(come_model* model, const come_generate_params& p) {
    come_job* job = nullptr;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
    if (!job) return nullptr;
    CHECK(come_job_wait(job, -1) == COME_OK, "wait: %s", come_last_error());
    come_clip* clip = nullptr;
    CHECK(come_job_take_clip(job, &clip) == COME_OK, "take: %s", come_last_error());
    come_job_free(job);
    return clip;
}

}  // namespace come_abi_test
