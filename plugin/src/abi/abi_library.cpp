// Library-wide entry points: versions, thread count, last error.
#include <ATen/Parallel.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "abi/abi_guard.hpp"
#include "come/come.h"

using come::abi::abiCall;
using come::abi::AbiError;

extern "C" {

COME_API uint32_t come_abi_version(void) {
    return COME_ABI_VERSION;
}

#define COME_STRINGIFY2(x) #x
#define COME_STRINGIFY(x) COME_STRINGIFY2(x)

COME_API const char* come_version_string(void) {
    // From come.h's numbers, which CMake also reads for the shared library's version.
    return "come " COME_STRINGIFY(COME_VERSION_MAJOR) "." COME_STRINGIFY(
        COME_VERSION_MINOR) "." COME_STRINGIFY(COME_VERSION_PATCH);
}

COME_API come_status come_set_num_threads(int32_t threads) {
    return abiCall([&]() -> come_status {
        static std::once_flag once;
        static std::atomic<bool> applied{false};
        if (threads > 4096)
            throw AbiError(COME_ERR_ARG, "come_set_num_threads: absurd thread count");
        const int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
        std::call_once(once, [&] {
            at::set_num_threads(n > 0 ? n : 1);
            applied = true;
        });
        return COME_OK;
    });
}

COME_API const char* come_last_error(void) {
    return come::abi::lastError();
}

}  // extern "C"
