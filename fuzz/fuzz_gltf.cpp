// glTF / GLB characters: from bytes (external URIs refused), and through the file loader with
// its first animation sampled (relative URIs point into an empty folder).
#include "come/skeleton/character_gltf.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace come;
    const std::string_view input = fuzz::bytes(data, size);
    CharacterLimits limits;  // the defaults are what users get
    fuzz::expectOnlyRuntimeErrors([&] { (void)parseCharacterGltf(input, "fuzz.glb", "", limits); });
    fuzz::expectOnlyRuntimeErrors([&] {
        const bool binary = size >= 4 && input.substr(0, 4) == "glTF";
        (void)loadAnimatedGltf(fuzz::writeInput(input, binary ? "in.glb" : "in.gltf").string(),
                               20.0f, limits);
    });
    return 0;
}
