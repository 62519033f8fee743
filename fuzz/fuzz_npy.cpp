// .npy bytes: the header parser, then the HumanML3D layout checks.
#include "come/skeleton/npy.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    fuzz::expectOnlyRuntimeErrors([&] {
        const NpyArray array = parseNpy(fuzz::bytes(data, size), "fuzz.npy");
        int64_t numel = 1;
        for (int64_t d : array.shape) numel *= d;
        if (size_t(numel) != array.data.size()) fuzz::broken("npy shape does not match the data");
        fuzz::expectOnlyRuntimeErrors([&] { (void)featureClipFromNpy(array, "fuzz.npy"); });
        fuzz::expectOnlyRuntimeErrors([&] { (void)jointClipFromNpy(array, "fuzz.npy"); });
    });
    return 0;
}
