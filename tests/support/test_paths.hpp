#pragma once
/// \file test_paths.hpp
/// \brief Where the tests find ../shared (reference problems, models). Set by CMake.
#include <string>

#ifndef LEGQP_SHARED_DIR
#error "LEGQP_SHARED_DIR must be defined by the build"
#endif

namespace legqp::test {
inline std::string shared_path(const std::string& rel) { return std::string(LEGQP_SHARED_DIR) + "/" + rel; }
}  // namespace legqp::test
