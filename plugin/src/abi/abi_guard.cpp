#include "abi/abi_guard.hpp"

#include <filesystem>
#include <new>
#include <stdexcept>

#include "abi/abi_log.hpp"
#include "runtime/job.hpp"
#include "runtime/request_validation.hpp"

namespace come::abi {

namespace {
thread_local std::string tlsLastError;

come_status fail(come_status status, const std::string& message) {
    tlsLastError = message;
    logMessage(status == COME_ERR_CANCELLED                               ? COME_LOG_INFO
               : status == COME_ERR_ARG || status == COME_ERR_UNSUPPORTED ? COME_LOG_WARNING
                                                                          : COME_LOG_ERROR,
               message);
    return status;
}
}  // namespace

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
        return fail(e.status, e.message);
    } catch (const Cancelled& e) {
        return fail(COME_ERR_CANCELLED, e.what());
    } catch (const std::bad_alloc&) {
        return fail(COME_ERR_INTERNAL, "out of memory");
    } catch (const std::filesystem::filesystem_error& e) {
        return fail(COME_ERR_IO, e.what());
    } catch (const UnsupportedRequest& e) {
        return fail(COME_ERR_UNSUPPORTED, e.what());
    } catch (const std::invalid_argument& e) {
        return fail(COME_ERR_ARG, e.what());
    } catch (const std::exception& e) {
        return fail(COME_ERR_INTERNAL, e.what());
    } catch (...) {
        return fail(COME_ERR_INTERNAL, "unknown error");
    }
}

}  // namespace come::abi
