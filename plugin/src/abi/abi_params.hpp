#pragma once
// Versioned parameter structs: the caller's struct_size says how much of the struct its header
// knew. It must be one of the struct's published sizes (a size between two would cut a field);
// fields past it keep their defaults. Sizes above this library's struct are refused (a newer
// header asks for things this library cannot honour).
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <string>
#include <type_traits>

#include "abi/abi_guard.hpp"

namespace come::abi {

inline void requirePublishedSize(uint32_t size, std::initializer_list<uint32_t> published,
                                 const char* what) {
    for (uint32_t s : published)
        if (size == s) return;
    std::string sizes;
    for (uint32_t s : published) sizes += (sizes.empty() ? "" : ", ") + std::to_string(s);
    throw AbiError(COME_ERR_ARG,
                   std::string(what) + " is " + std::to_string(size) + "; this library (" +
                       come_version_string() + ") knows the sizes " + sizes +
                       (size > *(published.end() - 1) ? " (the caller's come.h is newer)" : "") +
                       ": fill the struct with its *_params_init(&p, sizeof p)");
}

// The caller's struct over the defaults (nullptr: the defaults).
template <typename Params>
Params readParams(const Params* given, const Params& defaults,
                  std::initializer_list<uint32_t> published, const char* what) {
    static_assert(std::is_trivially_copyable_v<Params>);
    if (!given) return defaults;
    const uint32_t size = given->struct_size;
    requirePublishedSize(size, published, (std::string(what) + ".struct_size").c_str());
    Params out = defaults;
    std::memcpy(&out, given, size);
    out.struct_size = sizeof(Params);
    return out;
}

// come_*_params_init: the defaults' first `size` bytes, struct_size = size.
template <typename Params>
void initParams(Params* params, uint32_t size, const Params& defaults,
                std::initializer_list<uint32_t> published, const char* what) {
    require(params != nullptr, std::string(what) + ": params is NULL");
    requirePublishedSize(size, published, (std::string(what) + ": size").c_str());
    Params filled = defaults;
    filled.struct_size = size;
    std::memcpy(params, &filled, size);
}

}  // namespace come::abi
