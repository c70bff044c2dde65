#pragma once
/// \file condensing.hpp
/// \brief The condensing module: block rule, partial condensing (OcpQp -> OcpQp), full condensing (OcpQp ->
/// DenseQp), and the condense -> solve -> expand facade over any solver (`CondensedSolver`).

#include "legqp/condensing/block_partition.hpp"
#include "legqp/condensing/condensed_solver.hpp"
#include "legqp/condensing/full_condensing.hpp"
#include "legqp/condensing/partial_condensing.hpp"
