#pragma once
// The log sink behind come_set_log_callback: the library's messages and, through a LibTorch
// warning handler installed on the threads that run its work, LibTorch's warnings.
#include <cstdint>
#include <string>

namespace c10 {
class WarningHandler;
}

namespace come::abi {

// Sends `message` to the callback when one is set for `level`; never throws. Calls made while
// the calling thread is inside the callback are dropped (no re-entry, no deadlock).
void logMessage(int32_t level, const std::string& message);
bool logEnabled(int32_t level);

// While alive, LibTorch warnings raised on this thread go to the log (as COME_LOG_WARNING) when
// a callback is set, or to LibTorch's default handler (stderr) when not. LibTorch 1.13's handler
// is per thread, so each thread that runs library work holds one.
class TorchWarningsToLog {
  public:
    TorchWarningsToLog();
    ~TorchWarningsToLog();
    TorchWarningsToLog(const TorchWarningsToLog&) = delete;
    TorchWarningsToLog& operator=(const TorchWarningsToLog&) = delete;

  private:
    void* previous_;
};

// This thread's LibTorch warning handler, read and set alike on LibTorch 1.13 (c10::Warning)
// and 2.x (c10::WarningUtils).
c10::WarningHandler* torchWarningHandler();
void setTorchWarningHandler(c10::WarningHandler* handler);

}  // namespace come::abi
