# The C ABI as engines use it: a plain-C host that dlopens libcome, and a separate project that
# finds an installed libcome with find_package(come).
if(NOT TARGET come_plugin)
    return()
endif()
set(model_dir "${CMAKE_CURRENT_BINARY_DIR}/random-model")
add_test(NAME abi.make_random_model
    COMMAND come_cli make-random-model --out "${model_dir}" --config tiny --seed 7)
set_tests_properties(abi.make_random_model PROPERTIES FIXTURES_SETUP abi_model LABELS unit)

# The stale host: built against the version-1 header (v1/come/come.h, frozen), run against the
# current library, as an engine binary built before the appended fields and functions.
add_executable(abi_host abi_host.c)
set_target_properties(abi_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(abi_host PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/v1")
target_compile_options(abi_host PRIVATE -Wall -Wextra -Werror -pedantic)
target_compile_definitions(abi_host PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(abi_host PRIVATE ${CMAKE_DL_LIBS} Threads::Threads m)
add_dependencies(abi_host come_plugin)
add_test(NAME abi.dlopen_host
    COMMAND abi_host $<TARGET_FILE:come_plugin> "${model_dir}" "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(abi.dlopen_host PROPERTIES FIXTURES_REQUIRED abi_model LABELS unit TIMEOUT 600)
if(COME_SANITIZE)
    # LeakSanitizer's tracer crashes scanning a process that has dlclosed libcome (its OpenMP
    # threads outlive the library); abi.soak, which links libcome, checks the same code for leaks.
    set_tests_properties(abi.dlopen_host PROPERTIES ENVIRONMENT "${COME_ASAN_WITHOUT_LEAK_CHECK}")
endif()

# Soak: four threads starting, polling, cancelling and freeing jobs on one shared model, RSS
# bounded across rounds, clips identical to single runs; hostile use abi_host.c does not cover;
# everything since version 1 (params sizes, batches, come_generate, logs, model queries, loads).
add_executable(abi_soak abi_soak.cpp)
target_link_libraries(abi_soak PRIVATE come_plugin Threads::Threads)
come_target_warnings(abi_soak)
add_test(NAME abi.soak COMMAND abi_soak "${model_dir}" "${CMAKE_CURRENT_BINARY_DIR}/soak")
set_tests_properties(abi.soak PROPERTIES FIXTURES_REQUIRED abi_model LABELS unit TIMEOUT 300)

# What came after version 1, through come.h and come.hpp: params sizes, failure values, model
# information, batches, come_generate, logs, model loads, polls racing a free, trajectories.
add_executable(abi_features abi_features.cpp)
target_link_libraries(abi_features PRIVATE come_plugin nlohmann_json::nlohmann_json
    Threads::Threads)
come_target_warnings(abi_features)
add_test(NAME abi.features COMMAND abi_features "${model_dir}")
set_tests_properties(abi.features PROPERTIES FIXTURES_REQUIRED abi_model LABELS unit TIMEOUT 300)

add_test(NAME abi.find_package_example
    COMMAND ${CMAKE_COMMAND}
        -DBUILD_DIR=${PROJECT_BINARY_DIR}
        -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/plugin/examples/minimal_host
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find-package
        -DMODEL_DIR=${model_dir}
        # A sanitized libcome needs the ASan runtime first in the host's library list.
        "-DHOST_LINK_FLAGS=${COME_SANITIZE_FLAGS}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_example.cmake)
set_tests_properties(abi.find_package_example PROPERTIES FIXTURES_REQUIRED abi_model LABELS unit
    TIMEOUT 600)

# The log sink's LibTorch warning route, inside the library (no ABI call raises a warning on
# purpose): a TORCH_WARN on a thread that runs library work reaches the log callback.
come_add_test(NAME test_abi_log LABEL unit
    SOURCES abi_log_test.cpp "${PROJECT_SOURCE_DIR}/plugin/src/abi/abi_log.cpp"
        "${PROJECT_SOURCE_DIR}/plugin/src/abi/abi_guard.cpp"
    LIBS come_runtime)
target_include_directories(test_abi_log PRIVATE "${PROJECT_SOURCE_DIR}/plugin/include"
    "${PROJECT_SOURCE_DIR}/plugin/src")
