# Where generation runs (runtime/compute_device): device and precision parsing, and the same
# request on every placement this machine has (a random tiny model; CUDA cases skip without a GPU).
come_add_test(NAME test_compute_device LABEL unit SOURCES compute_device_test.cpp
    LIBS come_runtime)
