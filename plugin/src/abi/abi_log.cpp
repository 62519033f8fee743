#include "abi/abi_log.hpp"

#include <c10/util/Exception.h>
#include <torch/version.h>

#include <atomic>
#include <mutex>

#include "abi/abi_guard.hpp"
#include "come/come.h"

namespace come::abi {

namespace {

struct Sink {
    std::mutex mutex;  // held while the callback runs: never two calls at once
    come_log_fn fn = nullptr;
    void* userData = nullptr;
    std::atomic<int32_t> minLevel{COME_LOG_ERROR + 1};  // nothing is on until a callback is set
};

Sink& sink() {
    static Sink* s = new Sink;  // never destroyed: workers may log during exit
    return *s;
}

thread_local bool tlsInCallback = false;

void logTorchWarning(const c10::SourceLocation& where, const std::string& message) {
    logMessage(COME_LOG_WARNING, std::string("LibTorch: ") + message + " (" + where.file + ":" +
                                     std::to_string(where.line) + ")");
}

// LibTorch 2 hands the handler one c10::Warning and moved the handler's accessors to
// c10::WarningUtils; 1.13 passes the parts.
#if TORCH_VERSION_MAJOR >= 2
class ToLog final : public c10::WarningHandler {
  public:
    void process(const c10::Warning& warning) override {
        if (!logEnabled(COME_LOG_WARNING)) {
            c10::WarningHandler::process(warning);  // stderr, as by default
            return;
        }
        logTorchWarning(warning.source_location(), warning.msg());
    }
};
#else
class ToLog final : public c10::WarningHandler {
  public:
    void process(const c10::SourceLocation& where, const std::string& message,
                 bool verbatim) override {
        if (!logEnabled(COME_LOG_WARNING)) {
            c10::WarningHandler::process(where, message, verbatim);  // stderr, as by default
            return;
        }
        logTorchWarning(where, message);
    }
};
#endif

ToLog& torchHandler() {
    static ToLog* handler = new ToLog;  // never destroyed: LibTorch may hold it on any thread
    return *handler;
}

}  // namespace

bool logEnabled(int32_t level) {
    return level >= sink().minLevel.load(std::memory_order_relaxed);
}

void logMessage(int32_t level, const std::string& message) {
    if (!logEnabled(level) || tlsInCallback) return;
    try {
        Sink& s = sink();
        std::lock_guard<std::mutex> lock(s.mutex);
        if (!s.fn || level < s.minLevel.load()) return;
        tlsInCallback = true;
        s.fn(level, message.c_str(), s.userData);
        tlsInCallback = false;
    } catch (...) {
        tlsInCallback = false;  // a lock failure or an exception from a C++ callback: dropped
    }
}

TorchWarningsToLog::TorchWarningsToLog() : previous_(torchWarningHandler()) {
    setTorchWarningHandler(&torchHandler());
}

TorchWarningsToLog::~TorchWarningsToLog() {
    setTorchWarningHandler(static_cast<c10::WarningHandler*>(previous_));
}

#if TORCH_VERSION_MAJOR >= 2
c10::WarningHandler* torchWarningHandler() {
    return c10::WarningUtils::get_warning_handler();
}
void setTorchWarningHandler(c10::WarningHandler* handler) {
    c10::WarningUtils::set_warning_handler(handler);
}
#else
c10::WarningHandler* torchWarningHandler() {
    return c10::Warning::get_warning_handler();
}
void setTorchWarningHandler(c10::WarningHandler* handler) {
    c10::Warning::set_warning_handler(handler);
}
#endif

}  // namespace come::abi

using come::abi::abiCall;
using come::abi::AbiError;

extern "C" COME_API come_status come_set_log_callback(come_log_fn fn, void* user_data,
                                                      int32_t min_level) {
    return abiCall([&]() -> come_status {
        if (come::abi::tlsInCallback)
            throw AbiError(COME_ERR_ARG,
                           "come_set_log_callback: called from inside the log callback");
        if (fn && (min_level < COME_LOG_DEBUG || min_level > COME_LOG_ERROR))
            throw AbiError(COME_ERR_ARG, "come_set_log_callback: min_level " +
                                             std::to_string(min_level) +
                                             " is not a COME_LOG_* value");
        auto& s = come::abi::sink();
        std::lock_guard<std::mutex> lock(s.mutex);  // waits for a callback running elsewhere
        s.fn = fn;
        s.userData = fn ? user_data : nullptr;
        s.minLevel = fn ? min_level : COME_LOG_ERROR + 1;
        return COME_OK;
    });
}
