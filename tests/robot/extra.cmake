# The URDF check needs an XML reader (test only; the library needs Eigen alone).
find_library(LEGQP_TINYXML2_LIB tinyxml2 REQUIRED)
add_library(legqp_test_robot_deps INTERFACE)
target_link_libraries(legqp_test_robot_deps INTERFACE ${LEGQP_TINYXML2_LIB})
