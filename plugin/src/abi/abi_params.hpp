#pragma once
// Reading versioned parameter structs: the caller's struct_size says how much of the struct its
// header knew. Fields past it keep their defaults; sizes below the first version or above this
// library's struct are refused (a newer header asks for things this library cannot honour).
#include <cstddef>
#include <cstring>
#include <string>

#include "abi/abi_guard.hpp"

namespace come::abi {

template <typename Params>
Params readParams(const Params* given, const Params& defaults, size_t firstVersionSize,
                  const char* what) {
    if (!given) return defaults;
    const uint32_t size = given->struct_size;
    if (size < firstVersionSize || size > sizeof(Params))
        throw AbiError(COME_ERR_ARG, std::string(what) + ".struct_size is " + std::to_string(size) +
                                         "; expected " + std::to_string(sizeof(Params)) +
                                         " (fill it with the *_default_params() function)");
    Params out = defaults;
    std::memcpy(&out, given, size);
    out.struct_size = sizeof(Params);
    return out;
}

}  // namespace come::abi
