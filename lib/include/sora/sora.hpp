// SPDX-License-Identifier: MIT
// sora — umbrella header for the floating-point core.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include "sora/conventions.hpp"
#include "sora/euler.hpp"
#include "sora/half_angle.hpp"
#include "sora/integrator.hpp"
#include "sora/mat3.hpp"
#include "sora/quat.hpp"
#include "sora/rotation.hpp"
#include "sora/scalar.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"
