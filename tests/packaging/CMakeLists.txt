# A tiny downstream project: what a user of an installed legqp writes. Built by the test
# tools.install_and_find_package against a temporary install prefix.
cmake_minimum_required(VERSION 3.23)
project(legqp_consumer LANGUAGES CXX)

find_package(legqp 0.1 REQUIRED)

add_executable(legqp_consumer main.cpp)
target_link_libraries(legqp_consumer PRIVATE legqp::legqp)
# The public headers must stay warning-free in users' builds.
target_compile_options(legqp_consumer PRIVATE -Wall -Wextra -Werror)
