come_add_test(NAME test_diffusion_unit LABEL unit
    SOURCES schedule_test.cpp forward_process_test.cpp sampler_test.cpp guidance_test.cpp
    LIBS come_diffusion come_skeleton)
