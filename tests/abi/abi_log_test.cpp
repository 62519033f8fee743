// The log sink inside libcome: LibTorch warnings raised on a thread that holds
// TorchWarningsToLog reach the log callback (LibTorch 1.13's warning handler is per thread);
// without one, or with no callback set, they stay with LibTorch's own handler.
#include <c10/util/Exception.h>
#include <gtest/gtest.h>
#include <torch/version.h>

#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "abi/abi_log.hpp"
#include "come/come.h"

namespace {

struct Captured {
    std::mutex mutex;
    std::vector<std::pair<int32_t, std::string>> messages;
};

void capture(int32_t level, const char* message, void* userData) {
    auto* c = static_cast<Captured*>(userData);
    std::lock_guard<std::mutex> lock(c->mutex);
    c->messages.emplace_back(level, message);
}

// A handler that records what LibTorch's own path would have printed.
struct Recording final : c10::WarningHandler {
#if TORCH_VERSION_MAJOR >= 2
    void process(const c10::Warning& warning) override {
        messages.push_back(warning.msg());
    }
#else
    void process(const c10::SourceLocation&, const std::string& message, bool) override {
        messages.push_back(message);
    }
#endif
    std::vector<std::string> messages;
};

// Installs a handler on this thread for its scope.
class HandlerScope {
  public:
    explicit HandlerScope(c10::WarningHandler* handler)
        : previous_(come::abi::torchWarningHandler()) {
        come::abi::setTorchWarningHandler(handler);
    }
    ~HandlerScope() { come::abi::setTorchWarningHandler(previous_); }

  private:
    c10::WarningHandler* previous_;
};

TEST(AbiLog, TorchWarningsOnALibraryThreadReachTheCallback) {
    Captured captured;
    ASSERT_EQ(come_set_log_callback(capture, &captured, COME_LOG_DEBUG), COME_OK);
    std::thread([] {
        come::abi::TorchWarningsToLog route;
        TORCH_WARN("a warning from inside a job");
    }).join();
    ASSERT_EQ(captured.messages.size(), 1u);
    EXPECT_EQ(captured.messages[0].first, COME_LOG_WARNING);
    EXPECT_NE(captured.messages[0].second.find("LibTorch: a warning from inside a job"),
              std::string::npos)
        << captured.messages[0].second;
    EXPECT_NE(captured.messages[0].second.find("abi_log_test.cpp"), std::string::npos);

    // A thread without the route keeps LibTorch's handler: nothing reaches the callback.
    std::thread([] {
        Recording own;
        HandlerScope guard(&own);
        TORCH_WARN("a warning elsewhere");
        EXPECT_EQ(own.messages.size(), 1u);
    }).join();
    EXPECT_EQ(captured.messages.size(), 1u);
    EXPECT_EQ(come_set_log_callback(nullptr, nullptr, 0), COME_OK);
}

TEST(AbiLog, TheRouteRestoresTheHandlerAndFallsBackWithoutACallback) {
    ASSERT_EQ(come_set_log_callback(nullptr, nullptr, 0), COME_OK);
    Recording own;
    HandlerScope guard(&own);
    {
        come::abi::TorchWarningsToLog route;
        EXPECT_NE(come::abi::torchWarningHandler(), &own);
        // No callback: the warning goes to LibTorch's default handler (stderr), not lost in ours.
        TORCH_WARN("printed by LibTorch");
    }
    EXPECT_EQ(come::abi::torchWarningHandler(), &own);
    TORCH_WARN("after the route");
    EXPECT_EQ(own.messages.size(), 1u);
}

TEST(AbiLog, LevelsBelowTheMinimumAreDropped) {
    Captured captured;
    ASSERT_EQ(come_set_log_callback(capture, &captured, COME_LOG_WARNING), COME_OK);
    come::abi::logMessage(COME_LOG_INFO, "info");
    come::abi::logMessage(COME_LOG_ERROR, "error");
    EXPECT_EQ(come_set_log_callback(nullptr, nullptr, 0), COME_OK);
    come::abi::logMessage(COME_LOG_ERROR, "after off");
    ASSERT_EQ(captured.messages.size(), 1u);
    EXPECT_EQ(captured.messages[0].second, "error");
}

}  // namespace
