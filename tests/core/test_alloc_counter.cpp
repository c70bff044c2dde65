// The allocation counter must see Eigen's heap use, or every zero-allocation test would pass vacuously.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "alloc_counter.hpp"

TEST(AllocationCounter, SeesEigenDynamicTemporaries) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(20, 20);
  Eigen::VectorXd x = Eigen::VectorXd::Random(20);
  Eigen::VectorXd y(20);
  std::size_t with_temp = 0, without_temp = 0;
  {
    legqp::test::AllocationWindow w;
    y = a * x;  // evaluates the product into a heap temporary
    with_temp = w.count();
  }
  {
    legqp::test::AllocationWindow w;
    y.noalias() = a * x;
    without_temp = w.count();
  }
  EXPECT_GE(with_temp, 1u);
  EXPECT_EQ(without_temp, 0u);
}

namespace {
int* volatile g_escape = nullptr;  // keeps the compiler from eliding the new/delete pair
}

TEST(AllocationCounter, SeesOperatorNew) {
  legqp::test::AllocationWindow w;
  g_escape = new int(3);
  const std::size_t n = w.count();
  delete g_escape;
  EXPECT_GE(n, 1u);
}
