# GoogleTest suite. Labels: unit (fast, no data), data (needs ../shared), model (shipped weights),
# gl (Xvfb). Each area's tests live in tests/<area>/ with their own CMakeLists.txt.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(come_test_support STATIC support/shared_dir.cpp)
target_include_directories(come_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(come_test_support PUBLIC GTest::gtest)
target_compile_definitions(come_test_support PRIVATE
    COME_DEFAULT_SHARED_DIR="${COME_SHARED_DIR}"
    COME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    COME_BINARY_DIR="${PROJECT_BINARY_DIR}")

# Sanitizer build: for the few processes whose leak report LeakSanitizer cannot make (see the
# callers); address and undefined-behaviour errors still abort them.
set(COME_ASAN_WITHOUT_LEAK_CHECK "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")

# come_add_test(NAME name LABEL label SOURCES ... LIBS ... [TIMEOUT s] [NO_LEAK_CHECK])
# NO_LEAK_CHECK: COME_ASAN_WITHOUT_LEAK_CHECK for these tests in the sanitizer build.
function(come_add_test)
    cmake_parse_arguments(ARG "NO_LEAK_CHECK" "NAME;LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
    if(NOT ARG_TIMEOUT)
        set(ARG_TIMEOUT 600)
    endif()
    set(extra_properties)
    if(COME_SANITIZE AND ARG_NO_LEAK_CHECK)
        set(extra_properties ENVIRONMENT "${COME_ASAN_WITHOUT_LEAK_CHECK}")
    endif()
    add_executable(${ARG_NAME} ${ARG_SOURCES})
    # Tests are one or a few files, and GoogleTest fixtures in anonymous namespaces warn
    # (-Wsubobject-linkage) once a unity file includes them: no batching here.
    set_target_properties(${ARG_NAME} PROPERTIES UNITY_BUILD OFF)
    target_link_libraries(${ARG_NAME} PRIVATE come_test_support GTest::gtest_main ${ARG_LIBS})
    come_target_warnings(${ARG_NAME})
    foreach(lib IN LISTS ARG_LIBS)
        if(lib MATCHES "^come_(diffusion|text|model|runtime|train|eval)$")
            come_use_torch_pch(${ARG_NAME})
            break()
        endif()
    endforeach()
    gtest_discover_tests(${ARG_NAME}
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
        # No ENVIRONMENT: the support library falls back to the configured ../shared and this
        # build's bin/ (COME_SHARED_DIR / COME_BIN_DIR in the caller's environment still win).
        PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} ${extra_properties}
        DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB COME_TEST_AREAS LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(area IN LISTS COME_TEST_AREAS)
    if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt)
        add_subdirectory(${area})
    endif()
endforeach()
