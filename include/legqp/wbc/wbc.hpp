#pragma once
/// \file wbc.hpp
/// \brief The whole-body controllers: ReducedTsid (30 variables for the Go2) and FullTsid (42 variables).

#include "legqp/wbc/full_tsid.hpp"
#include "legqp/wbc/reduced_tsid.hpp"
#include "legqp/wbc/tsid_common.hpp"
