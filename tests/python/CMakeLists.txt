# The Python binding (integrations/python) installed with pip into the project's virtual
# environment and tested with pytest against this build's libcome and the shipped model.
if(NOT TARGET come_plugin)
    return()
endif()
set(COME_PYTHON_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH
    "Virtual environment with the binding's test tools (tools/setup.sh --with-test-tools)")
add_test(NAME python.binding
    COMMAND "${PROJECT_SOURCE_DIR}/integrations/python/run_tests.sh" "${COME_PYTHON_VENV}"
        $<TARGET_FILE:come_plugin>)
set_tests_properties(python.binding PROPERTIES LABELS model SKIP_RETURN_CODE 77 TIMEOUT 600
    ENVIRONMENT "COME_DEFAULT_SHARED_DIR=${COME_SHARED_DIR};COME_THREADS=1")
