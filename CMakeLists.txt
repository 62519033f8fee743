cmake_minimum_required(VERSION 3.18)
project(come VERSION 0.1.0 DESCRIPTION "COME continuous motion diffusion: text to motion" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(COME_BUILD_VIEWER "Build the OpenGL viewer (GLFW, Dear ImGui)" ON)
option(COME_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COME_BUILD_BENCH "Build the benchmarks" ON)
option(COME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Unity builds: every LibTorch translation unit spends ~6 s loading the precompiled torch header
# before it compiles a line of its own, so batching a target's sources into a few files saves
# about a third of a clean build. OFF gives one object per source (faster incremental edits).
option(COME_UNITY_BUILD "Compile each target's sources in batches (faster clean builds)" ON)
set(CMAKE_UNITY_BUILD ${COME_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
set(COME_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "The read-only shared material (data, goldens); tests skip what needs it when it is absent")

include(ComeWarnings)
if(COME_SANITIZE)
    set(COME_SANITIZE_FLAGS -fsanitize=address,undefined)  # also what a sanitized libcome's host links
    add_compile_options(${COME_SANITIZE_FLAGS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(${COME_SANITIZE_FLAGS})
endif()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(assimp REQUIRED)
find_package(Torch REQUIRED)

add_subdirectory(skeleton)
add_subdirectory(plugin)
add_subdirectory(tools)
if(COME_BUILD_VIEWER)
    add_subdirectory(viewer)
endif()
if(COME_BUILD_BENCH)
    add_subdirectory(bench)
endif()
add_subdirectory(integrations/blender)  # the Blender add-on's zip (needs libcome)

# What tools/demo.sh runs (libcome, `come`, the viewer), built without the tests and benchmarks.
add_custom_target(come_apps)
foreach(app come_plugin come_cli come_viewer)
    if(TARGET ${app})
        add_dependencies(come_apps ${app})
    endif()
endforeach()
if(COME_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
    add_subdirectory(fuzz)  # replays the fuzz corpus and crash files (fuzz/CMakeLists.txt)
endif()
