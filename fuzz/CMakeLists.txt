# Fuzz targets for every parser of outside input that needs no LibTorch, one file each
# (fuzz_<target>.cpp), seeds in corpus/<target>/, crash files in regressions/<target>/.
#
# Standalone (what tools/fuzz.sh does; no LibTorch needed to configure):
#   cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
# builds fuzz_<target> with libFuzzer, ASan and UBSan.
# Inside the main build (tests on): replay_<target> feeds corpus/ and regressions/ to the same
# code without libFuzzer, as the ctest tests fuzz_replay_<target> (label unit). A target's corpus
# folder must hold seeds and its regressions folder must exist (replay_main.cpp), so a renamed or
# emptied folder fails the test rather than replaying nothing.
cmake_minimum_required(VERSION 3.18)

set(COME_FUZZ_TARGETS bvh npy safetensors gzip captions rig_map trajectory gltf joint_map
    clip_tokenizer word_vocabulary model_config bert_tokenizer take_captions timeline
    joint_targets)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
    project(come_fuzz LANGUAGES C CXX)
    set(COME_FUZZ_STANDALONE ON)
    get_filename_component(COME_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "the fuzz build needs clang for libFuzzer: "
                            "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
    endif()
    # -O1 with line tables: fast to compile (CI builds this on every run), fast enough to fuzz,
    # and ASan reports still carry file:line.
    if(NOT CMAKE_BUILD_TYPE)
        set(CMAKE_BUILD_TYPE Fuzz CACHE STRING "Build type" FORCE)
    endif()
    set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only" CACHE STRING "Fuzz build flags")
    set(CMAKE_C_FLAGS_FUZZ "-O1 -gline-tables-only" CACHE STRING "Fuzz build flags")
    set(CMAKE_CXX_STANDARD 17)
    set(CMAKE_CXX_STANDARD_REQUIRED ON)
    set(CMAKE_CXX_EXTENSIONS OFF)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    list(APPEND CMAKE_MODULE_PATH "${COME_ROOT}/cmake")
    include(ComeWarnings)
    include(ComeSources)
    # Every object (the libraries too) carries coverage counters and both sanitizers; only the
    # fuzz executables link libFuzzer's main.
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
    find_package(Threads REQUIRED)
    find_package(nlohmann_json 3 REQUIRED)
    find_package(glm REQUIRED)
    find_package(TinyGLTF REQUIRED)
    find_package(assimp REQUIRED)
    find_package(ZLIB REQUIRED)
    add_subdirectory("${COME_ROOT}/skeleton" skeleton)
    come_area_library(come_io DIRS "${COME_ROOT}/plugin/src/io"
        DEPS come_skeleton nlohmann_json::nlohmann_json INCLUDES "${COME_ROOT}/plugin/src")
    target_link_libraries(come_io PRIVATE ZLIB::ZLIB)
else()
    set(COME_ROOT "${PROJECT_SOURCE_DIR}")
endif()

# The LibTorch-free part of the text and model areas, compiled on its own (come_text and
# come_model link LibTorch as a whole).
add_library(come_fuzz_text STATIC
    "${COME_ROOT}/plugin/src/text/bert_tokenizer.cpp"
    "${COME_ROOT}/plugin/src/text/bert_unicode.cpp"
    "${COME_ROOT}/plugin/src/text/bert_unicode_tables.cpp"
    "${COME_ROOT}/plugin/src/text/clip_tokenizer.cpp"
    "${COME_ROOT}/plugin/src/text/html_unescape.cpp"
    "${COME_ROOT}/plugin/src/text/unicode.cpp"
    "${COME_ROOT}/plugin/src/text/unicode_tables.cpp"
    "${COME_ROOT}/plugin/src/text/word_vocabulary.cpp"
    "${COME_ROOT}/plugin/src/model/config.cpp")
target_link_libraries(come_fuzz_text PUBLIC come_io come_skeleton nlohmann_json::nlohmann_json)
target_include_directories(come_fuzz_text PUBLIC "${COME_ROOT}/plugin/src")

# The LibTorch-free part of the runtime: timeline files and the composition requests they make.
add_library(come_fuzz_runtime STATIC
    "${COME_ROOT}/plugin/src/runtime/timeline_file.cpp"
    "${COME_ROOT}/plugin/src/runtime/composition_request.cpp"
    "${COME_ROOT}/plugin/src/runtime/request_validation.cpp")
target_link_libraries(come_fuzz_runtime PUBLIC come_skeleton nlohmann_json::nlohmann_json)
target_include_directories(come_fuzz_runtime PUBLIC "${COME_ROOT}/plugin/src")

# The project's own files that are good seeds (reviewed, small, committed under assets/).
set(COME_FUZZ_ASSET_SEEDS_captions "${COME_ROOT}/assets/captions/bandai.json")
set(COME_FUZZ_ASSET_SEEDS_rig_map "${COME_ROOT}/assets/rigs/bandai.json")
set(COME_FUZZ_ASSET_SEEDS_gltf "${COME_ROOT}/assets/characters/mannequin.glb")

foreach(target IN LISTS COME_FUZZ_TARGETS)
    if(target MATCHES "^(clip_tokenizer|word_vocabulary|model_config|bert_tokenizer)$")
        set(libs come_fuzz_text)
    elseif(target MATCHES "^(safetensors|gzip)$")
        set(libs come_io)
    elseif(target STREQUAL "timeline")
        set(libs come_fuzz_runtime)
    else()
        set(libs come_skeleton)
    endif()
    set(source "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp")
    if(COME_FUZZ_STANDALONE)
        add_executable(fuzz_${target} "${source}")
        target_link_libraries(fuzz_${target} PRIVATE ${libs})
        target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
        come_target_warnings(fuzz_${target})
        # Seeds from assets/ next to the build, so tools/fuzz.sh finds every seed folder there.
        set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds/${target}")
        file(MAKE_DIRECTORY "${seeds}")
        foreach(seed IN LISTS COME_FUZZ_ASSET_SEEDS_${target})
            file(COPY "${seed}" DESTINATION "${seeds}")
        endforeach()
    else()
        add_executable(replay_${target} "${source}" "${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp")
        target_link_libraries(replay_${target} PRIVATE ${libs})
        come_target_warnings(replay_${target})
        add_test(NAME fuzz_replay_${target}
            COMMAND replay_${target} --corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}"
                    --regressions "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}"
                    ${COME_FUZZ_ASSET_SEEDS_${target}})
        set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit TIMEOUT 300)
    endif()
endforeach()
