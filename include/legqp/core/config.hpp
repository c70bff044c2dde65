#pragma once
/// \file config.hpp
/// \brief Library-wide configuration: version, assertion macro, storage threshold.

#include <cassert>

#define LEGQP_VERSION_MAJOR 0
#define LEGQP_VERSION_MINOR 1
#define LEGQP_VERSION_PATCH 0

/// Programming-error check (index out of range, wrong runtime size). Compiled out with NDEBUG;
/// a user may define it before including legqp.
#ifndef LEGQP_ASSERT
#define LEGQP_ASSERT(cond, msg) assert((cond) && (msg))
#endif

namespace legqp {

/// Matrices with more elements than this are stored on the heap, allocated once at construction.
/// Eigen refuses fixed-size objects over 128 KiB; well below that, large fixed objects only cost stack.
inline constexpr int kFixedStorageMaxElements = 4096;

}  // namespace legqp
