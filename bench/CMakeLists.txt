# Benchmarks: speed and quality measured and printed (numbers go into the README), never asserted.
file(GLOB COME_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src IN LISTS COME_BENCH_SOURCES)
    get_filename_component(name ${src} NAME_WE)
    add_executable(bench_${name} ${src})
    set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
    target_link_libraries(bench_${name} PRIVATE come_runtime come_train come_skeleton)
    come_target_warnings(bench_${name})
    come_use_torch_pch(bench_${name})
endforeach()
target_compile_definitions(bench_latency PRIVATE
    COME_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/assets/models/default")
target_compile_definitions(bench_control_paths PRIVATE
    COME_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/assets/models/default")
target_link_libraries(bench_composition PRIVATE come_eval)
target_link_libraries(bench_control_paths PRIVATE come_eval)
target_compile_definitions(bench_composition PRIVATE COME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
