// safetensors header and body: every tensor a successful parse lists must lie inside the bytes
// (each byte is read, so ASan sees any view past the end) and be as long as its shape says.
#include "fuzz_support.hpp"
#include "io/safetensors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const auto file = io::SafetensorsFile::parse(std::string(fuzz::bytes(data, size)), "fuzz");
        unsigned sum = 0;
        for (const auto& t : file.tensors()) {
            if (size_t(t.numel()) * io::dtypeSize(t.dtype) != t.bytes)
                fuzz::broken("tensor byte count differs from its shape");
            for (size_t i = 0; i < t.bytes; ++i) sum += t.data[i];
            if (file.find(t.name) != &t) fuzz::broken("find() does not return the listed tensor");
        }
        for (const auto& item : file.metadata()) sum += unsigned(item.first.size());
        (void)sum;
    });
    return 0;
}
