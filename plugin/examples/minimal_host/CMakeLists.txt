# A separate project that uses an installed libcome through find_package(come), as an engine's
# build would. Built by the test suite against a staged install.
cmake_minimum_required(VERSION 3.16)
project(come_minimal_host C)
find_package(come 1.1 REQUIRED CONFIG)
add_executable(minimal_host main.c)
target_link_libraries(minimal_host PRIVATE come::come)
