# Warnings for the project's own targets (third-party headers are included as SYSTEM).
function(come_target_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()
