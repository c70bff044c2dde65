find_package(nlohmann_json 3 REQUIRED)

# Readers of the reference file formats (JSON OCP QPs, dense text QPs): for tools, tests and benchmarks only;
# the library headers under include/legqp need Eigen alone.
add_library(legqp_tools_io INTERFACE)
target_include_directories(legqp_tools_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legqp_tools_io INTERFACE legqp::legqp nlohmann_json::nlohmann_json)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/legqp_solve.cpp)
  add_executable(legqp-solve legqp_solve.cpp)
  target_link_libraries(legqp-solve PRIVATE legqp_tools_io)
  legqp_target_warnings(legqp-solve)
endif()
