#pragma once
// Every extern "C" function runs its body through abiCall: exceptions of any kind become a
// status plus the calling thread's last-error message, so nothing ever unwinds into the host.
#include <exception>
#include <string>

#include "come/come.h"

namespace come::abi {

// An error with a chosen status (anything else maps to COME_ERR_INTERNAL or by type).
struct AbiError : std::exception {
    AbiError(come_status s, std::string m) : status(s), message(std::move(m)) {}
    const char* what() const noexcept override { return message.c_str(); }
    come_status status;
    std::string message;
};

void setLastError(const std::string& message);
void clearLastError();
const char* lastError();
come_status statusForCurrentException();

template <typename Fn>
come_status abiCall(Fn&& fn) noexcept {
    try {
        clearLastError();
        return fn();
    } catch (...) {
        return statusForCurrentException();
    }
}

// For functions returning a count or a negative status.
template <typename Fn>
int64_t abiCount(Fn&& fn) noexcept {
    try {
        clearLastError();
        return fn();
    } catch (...) {
        return static_cast<int64_t>(statusForCurrentException());
    }
}

inline void require(bool condition, const std::string& message) {
    if (!condition) throw AbiError(COME_ERR_ARG, message);
}

}  // namespace come::abi
