#pragma once
/// \file condensing.hpp
/// \brief The condensing module: block rule, partial condensing (OcpQp -> OcpQp), full condensing (OcpQp -> DenseQp).

#include "legqp/condensing/block_partition.hpp"
#include "legqp/condensing/full_condensing.hpp"
#include "legqp/condensing/partial_condensing.hpp"
