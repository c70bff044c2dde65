find_package(nlohmann_json 3 REQUIRED)

# Readers of the reference file formats (JSON OCP QPs, dense text QPs): for tools, tests and benchmarks only;
# the library headers under include/legqp need Eigen alone.
add_library(legqp_tools_io INTERFACE)
target_include_directories(legqp_tools_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legqp_tools_io INTERFACE legqp::legqp nlohmann_json::nlohmann_json)

# legqp-solve runs the solvers of tools/solver_registry.hpp; it is built once the first of them (the Riccati IPM) exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/legqp_solve.cpp AND EXISTS ${PROJECT_SOURCE_DIR}/include/legqp/solvers/ocp/riccati_ipm.hpp)
  add_executable(legqp-solve legqp_solve.cpp)
  target_link_libraries(legqp-solve PRIVATE legqp_tools_io)
  legqp_target_warnings(legqp-solve)
endif()
