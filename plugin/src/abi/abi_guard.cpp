#include "abi/abi_guard.hpp"

#include <filesystem>
#include <new>
#include <stdexcept>

#include "runtime/job.hpp"

namespace come::abi {

namespace {
thread_local std::string tlsLastError;
}

void setLastError(const std::string& message) {
    tlsLastError = message;
}
void clearLastError() {
    tlsLastError.clear();
}
const char* lastError() {
    return tlsLastError.c_str();
}

come_status statusForCurrentException() {
    try {
        throw;
    } catch (const AbiError& e) {
        setLastError(e.message);
        return e.status;
    } catch (const Cancelled&) {
        setLastError("the job was cancelled");
        return COME_ERR_CANCELLED;
    } catch (const std::bad_alloc&) {
        setLastError("out of memory");
        return COME_ERR_INTERNAL;
    } catch (const std::filesystem::filesystem_error& e) {
        setLastError(e.what());
        return COME_ERR_IO;
    } catch (const std::invalid_argument& e) {
        setLastError(e.what());
        return COME_ERR_ARG;
    } catch (const std::exception& e) {
        setLastError(e.what());
        return COME_ERR_INTERNAL;
    } catch (...) {
        setLastError("unknown error");
        return COME_ERR_INTERNAL;
    }
}

}  // namespace come::abi
