#pragma once
// Reproducible MPC inputs for the builder tests: a trotting body with a yaw rate, footholds scattered around
// the nominal shoulders, and a measured state near the reference.
#include <random>

#include "legqp/mpc/srbd_mpc.hpp"

namespace legqp::test {

template <int N>
MpcInput<N> random_trot_input(unsigned seed, double dt = 0.05) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  MpcInput<N> in;
  const double yaw0 = 0.8 * noise(gen), yaw_rate = 0.5 * noise(gen);
  const Vec<3> v(0.5 + 0.2 * noise(gen), 0.2 * noise(gen), 0.0);
  const Vec<3> shoulder[4] = {{0.167, 0.1738, 0.0}, {0.167, -0.1738, 0.0}, {-0.197, 0.1738, 0.0},
                              {-0.197, -0.1738, 0.0}};
  const int phase = static_cast<int>(gen() % 10);
  for (int k = 0; k <= N; ++k) {
    auto& xr = in.xref[static_cast<std::size_t>(k)];
    xr.setZero();
    xr[2] = yaw0 + yaw_rate * dt * k;
    xr.template segment<3>(3) = Vec<3>(0.1 * noise(gen), 0.1 * noise(gen), 0.3) + v * dt * k;
    xr[8] = yaw_rate;
    xr.template segment<3>(9) = rot_z(xr[2]) * v;
    xr[12] = 9.8067;
  }
  for (int k = 0; k < N; ++k) {
    const bool first_pair = ((k + phase) / 5) % 2 == 0;  // trot: FL+RR, then FR+RL, 5 steps each
    const auto ku = static_cast<std::size_t>(k);
    in.contact[ku] = {first_pair, !first_pair, !first_pair, first_pair};
    const auto& xr = in.xref[ku];
    for (std::size_t i = 0; i < 4; ++i) {
      in.p_foot[ku][i] = xr.template segment<3>(3) + rot_z(xr[2]) * shoulder[i] +
                         Vec<3>(0.05 * noise(gen), 0.05 * noise(gen), -0.3 + 0.02 * noise(gen));
    }
  }
  in.x0 = in.xref[0];
  for (int i = 0; i < 12; ++i) in.x0[i] += 0.05 * noise(gen);
  in.yaw = in.x0[2];
  return in;
}

}  // namespace legqp::test
