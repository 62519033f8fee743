# Where generation runs (runtime/compute_device): device and precision parsing, and the same
# request on every placement this machine has (a random tiny model; CUDA cases skip without a GPU).
come_add_test(NAME test_compute_device LABEL unit SOURCES compute_device_test.cpp
    LIBS come_runtime)

# Timeline files and composition requests: parsing, the builders, every refusal naming its field.
come_add_test(NAME test_timeline_file LABEL unit SOURCES timeline_file_test.cpp
    LIBS come_runtime)

# Composition on the shipped model: a 16 s timeline, continuation, in-betweening, a span redone.
come_add_test(NAME test_composition LABEL model SOURCES composition_test.cpp
    LIBS come_runtime come_skeleton TIMEOUT 600)

# Constraint guidance, foot pinning and start headings on the shipped model: an arc, a wrist
# target, a pose, walks started along their paths.
come_add_test(NAME test_constraint_guidance LABEL model SOURCES constraint_guidance_test.cpp
    LIBS come_runtime come_eval come_skeleton TIMEOUT 600)

# Start headings without a model: turns about +Y, where a request's path starts, the heading that
# lines a prompt's own way of moving up with it.
come_add_test(NAME test_start_heading LABEL unit SOURCES start_heading_test.cpp
    LIBS come_runtime come_skeleton)
