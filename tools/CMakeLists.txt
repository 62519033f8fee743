# Training, evaluation and the `come` command-line tool. None of this goes into libcome.so.
include(ComeSources)
set(COME_TOOLS_SRC "${CMAKE_CURRENT_SOURCE_DIR}")

come_area_library(come_train DIRS "${COME_TOOLS_SRC}/train" DEPS come_runtime come_model
    INCLUDES ${COME_TOOLS_SRC})
come_area_library(come_eval DIRS "${COME_TOOLS_SRC}/eval" DEPS come_train come_runtime come_model
    INCLUDES ${COME_TOOLS_SRC})
come_use_torch_pch(come_train)
come_use_torch_pch(come_eval)
include("${COME_TOOLS_SRC}/train/train.cmake")  # c10d backends for distributed training

# Subcommands register themselves (tools/come/command.hpp), so their objects are linked directly.
file(GLOB COME_CLI_SOURCES CONFIGURE_DEPENDS "${COME_TOOLS_SRC}/come/*.cpp" "${COME_TOOLS_SRC}/come/commands/*.cpp")
add_executable(come_cli ${COME_CLI_SOURCES})
set_target_properties(come_cli PROPERTIES OUTPUT_NAME come RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(come_cli PRIVATE ${COME_TOOLS_SRC})
# The embedded default model of this source tree: `come generate` uses it when --model is absent.
target_compile_definitions(come_cli PRIVATE
    COME_DEFAULT_MODEL_DIR="${PROJECT_SOURCE_DIR}/assets/models/default"
    COME_DEFAULT_EVALUATOR_DIR="${PROJECT_SOURCE_DIR}/assets/evaluator")
target_link_libraries(come_cli PRIVATE come_eval come_train come_runtime come_skeleton Threads::Threads)
come_target_warnings(come_cli)
come_use_torch_pch(come_cli)
