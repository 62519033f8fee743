// gzip/zlib streams (the CLIP vocabulary is read gzipped): bounded inflate, strict trailer.
#include "fuzz_support.hpp"
#include "io/gzip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const std::string out = io::gunzip(fuzz::bytes(data, size), "fuzz.gz", size_t(64) << 10);
        if (out.size() > (size_t(64) << 10)) fuzz::broken("gunzip exceeded its output bound");
    });
    return 0;
}
