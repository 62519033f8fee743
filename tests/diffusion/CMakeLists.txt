come_add_test(NAME test_diffusion_unit LABEL unit
    SOURCES schedule_test.cpp forward_process_test.cpp sampler_test.cpp guidance_test.cpp
        known_sample_test.cpp lcm_test.cpp
    LIBS come_diffusion come_skeleton)
come_add_test(NAME test_diffusion_golden_file LABEL unit
    SOURCES golden_file_test.cpp reference_file.cpp
    LIBS come_diffusion come_skeleton)
come_add_test(NAME test_diffusion_golden LABEL data
    SOURCES golden_test.cpp
    LIBS come_diffusion come_skeleton)
come_add_test(NAME test_diffusion_golden_cli LABEL unit
    SOURCES golden_sampler_cli_test.cpp reference_file.cpp
    LIBS come_diffusion come_skeleton)
add_dependencies(test_diffusion_golden_cli come_cli)
