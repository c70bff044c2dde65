#pragma once
/// \file alloc_counter.hpp
/// \brief Counts heap allocations (malloc, calloc, realloc, memalign family, hence operator new too)
/// made by this thread inside an AllocationWindow. Eigen calls malloc directly, so malloc is interposed.

#include <cstddef>

namespace legqp::test {

/// Number of allocations counted since the window opened.
std::size_t allocations_in_window() noexcept;

/// \brief RAII window: counts allocations between construction and `count()`.
class AllocationWindow {
 public:
  AllocationWindow() noexcept;
  ~AllocationWindow();
  AllocationWindow(const AllocationWindow&) = delete;
  AllocationWindow& operator=(const AllocationWindow&) = delete;
  /// Allocations made by this thread since the window opened.
  [[nodiscard]] std::size_t count() const noexcept;
};

}  // namespace legqp::test
