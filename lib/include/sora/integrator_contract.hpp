// SPDX-License-Identifier: MIT
// sora — the contract every attitude integrator meets, stated once.
//
// SoraIntegrator<float>, SoraIntegrator<double>, SoraIntegratorFixed,
// ConingIntegrator<T, Order> and ConingIntegratorFixed<Order> have the same
// member names and signatures, so code written against one (a pipeline, a
// test, a main loop) switches to another by changing the type.
// sora::is_integrator_v<I> checks the shape at compile time (C++17 detection
// idiom, no concepts); sora::port::GyroPipeline static_asserts it.
//
// The contract, for an integrator I with I::Scalar S (float, double or
// Q2_30):
//
//   Types
//     I::Scalar          the attitude's scalar type.
//     I::RawScale        the raw path's scale k (rad per LSB per sample):
//                        {hi, lo} for floating point (hi * counts exact),
//                        FixedScale for fixed point.
//     I::Dt              the type of update()'s dt_s (S, or FixedScale).
//
//   Constants (double, whatever the Scalar, so that callers compare them
//   without knowing it)
//     I::max_step_angle_rad     largest per-step angle |phi| (rad) accepted,
//                               1024 pi: far beyond any real gyro (a full
//                               turn per sample is already aliased).
//     I::series_limit_sq_rad2   |phi|^2 (rad^2) up to which a step takes the
//                               per-sample path (no sqrt, division, trig or
//                               table); larger steps take an exact general
//                               path out of line. For the coning
//                               integrators |phi| is the interval's.
//
//   Construction and attitude (body -> reference, |q| = 1)
//     I(), I(const Quat<S>& q0)      identity, or q0 normalised.
//     reset(q0 = identity)           sets the attitude (and, for the coning
//                                    integrators, empties the history).
//     reset_to(const Quat<U>& q0)    the same from any scalar type.
//     orientation()                  const Quat<S>&.
//     orientation_as<U>()            Quat<U> (U float or double).
//
//   Raw path (16-bit counts, the firmware's fast path)
//     static make_raw_scale(double k) -> RawScale   k in rad per LSB per
//                                    sample (config time: double arithmetic).
//     static make_raw_scale(FixedScale k) -> RawScale   the same k given
//                                    exactly as mantissa 2^-shift, converted
//                                    with integer and S operations only (no
//                                    soft double on an FPU-less core). Both
//                                    give a RawScale that set_raw_scale()
//                                    refuses for an invalid k.
//     set_raw_scale(const RawScale& k) -> Status
//                                    ok; invalid_argument (k refused, old
//                                    scale kept) for a k <= 0, NaN, Inf or
//                                    outside the integrator's range.
//     raw_scale() -> RawScale        the scale in use (zero: none set).
//     update_raw(const Vec3<int16_t>& counts) -> Status
//     update_raw_reference(counts) -> Status   (reference-frame counts)
//                                    ok; failed_precondition (no scale set);
//                                    out_of_range (the step's angle exceeds
//                                    max_step_angle_rad or overflows);
//                                    data_loss when a count sits at a rail
//                                    (+32767 or -32768: the sensor clipped):
//                                    that sample is still integrated, as the
//                                    best value there is, and counted.
//
//   Rate path
//     update(const Vec3<S>& rate_rad_s, Dt dt_s) -> Status
//     update_reference(rate_rad_s, dt_s) -> Status
//                                    ok; invalid_argument for a NaN/Inf rate
//                                    or a dt_s that is NaN, Inf or <= 0 (or
//                                    an invalid FixedScale); out_of_range
//                                    past max_step_angle_rad.
//                                    (The fixed integrators take rates in any
//                                    int32 Q format; Vec3<S> is one of them.)
//
//   Counters
//     clipped_samples() -> uint32_t  raw samples integrated although a count
//                                    sat at a rail; wraps at 2^32.
//
//   Every error leaves the integrator exactly as it was: attitude, scale,
//   history and counters. Every Status is [[nodiscard]].
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>
#include <type_traits>
#include <utility>

#include "sora/fixed/fixed_scale.hpp"
#include "sora/quat.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora {

/// The largest per-step angle (rad) every integrator accepts: 1024 pi
/// (I::max_step_angle_rad). It keeps the argument reduction of the general
/// path accurate.
inline constexpr double max_step_angle_rad = 1024.0 * 3.14159265358979323846;

namespace detail::contract {

template <typename I>
using scalar_t = typename I::Scalar;

// Each check is a type that exists only when the expression is well formed
// with the stated result type; detected<> turns it into a bool.
template <typename, template <typename> class Op, typename = void>
struct detected : std::false_type {};
template <typename I, template <typename> class Op>
struct detected<I, Op, std::void_t<Op<I>>> : std::true_type {};

template <typename R, typename E>
using same_t = std::enable_if_t<std::is_same_v<R, E>>;

template <typename I>
using types = std::void_t<typename I::Scalar, typename I::RawScale, typename I::Dt>;
template <typename I>
using constants = std::enable_if_t<std::is_same_v<decltype(I::max_step_angle_rad), const double> &&
                                   std::is_same_v<decltype(I::series_limit_sq_rad2), const double>>;
template <typename I>
using construction = std::enable_if_t<std::is_default_constructible_v<I> &&
                                      std::is_constructible_v<I, const Quat<scalar_t<I>>&> &&
                                      !std::is_convertible_v<const Quat<scalar_t<I>>&, I>>;
template <typename I>
using reset =
    same_t<decltype(std::declval<I&>().reset(std::declval<const Quat<scalar_t<I>>&>())), void>;
template <typename I>
using reset_default = same_t<decltype(std::declval<I&>().reset()), void>;
template <typename I>
using reset_to =
    same_t<decltype(std::declval<I&>().reset_to(std::declval<const Quat<double>&>())), void>;
template <typename I>
using orientation =
    same_t<decltype(std::declval<const I&>().orientation()), const Quat<scalar_t<I>>&>;
template <typename I>
using orientation_as =
    same_t<decltype(std::declval<const I&>().template orientation_as<double>()), Quat<double>>;
template <typename I>
using make_raw_scale = same_t<decltype(I::make_raw_scale(1.0)), typename I::RawScale>;
template <typename I>
using make_raw_scale_fixed =
    same_t<decltype(I::make_raw_scale(std::declval<FixedScale>())), typename I::RawScale>;
template <typename I>
using set_raw_scale =
    same_t<decltype(std::declval<I&>().set_raw_scale(std::declval<const typename I::RawScale&>())),
           Status>;
template <typename I>
using raw_scale = same_t<decltype(std::declval<const I&>().raw_scale()), typename I::RawScale>;
template <typename I>
using update_raw =
    same_t<decltype(std::declval<I&>().update_raw(std::declval<const Vec3<std::int16_t>&>())),
           Status>;
template <typename I>
using update_raw_reference = same_t<decltype(std::declval<I&>().update_raw_reference(
                                        std::declval<const Vec3<std::int16_t>&>())),
                                    Status>;
template <typename I>
using update = same_t<decltype(std::declval<I&>().update(std::declval<const Vec3<scalar_t<I>>&>(),
                                                         std::declval<typename I::Dt>())),
                      Status>;
template <typename I>
using update_reference =
    same_t<decltype(std::declval<I&>().update_reference(std::declval<const Vec3<scalar_t<I>>&>(),
                                                        std::declval<typename I::Dt>())),
           Status>;
template <typename I>
using clipped_samples = same_t<decltype(std::declval<const I&>().clipped_samples()), std::uint32_t>;

}  // namespace detail::contract

/// True when I meets the integrator contract above (every member, with the
/// stated signature and result type).
template <typename I>
inline constexpr bool is_integrator_v = [] {
  namespace c = detail::contract;
  if constexpr (!c::detected<I, c::types>::value) {
    return false;
  } else {
    return c::detected<I, c::constants>::value && c::detected<I, c::construction>::value &&
           c::detected<I, c::reset>::value && c::detected<I, c::reset_default>::value &&
           c::detected<I, c::reset_to>::value && c::detected<I, c::orientation>::value &&
           c::detected<I, c::orientation_as>::value && c::detected<I, c::make_raw_scale>::value &&
           c::detected<I, c::make_raw_scale_fixed>::value &&
           c::detected<I, c::set_raw_scale>::value && c::detected<I, c::raw_scale>::value &&
           c::detected<I, c::update_raw>::value && c::detected<I, c::update_raw_reference>::value &&
           c::detected<I, c::update>::value && c::detected<I, c::update_reference>::value &&
           c::detected<I, c::clipped_samples>::value;
  }
}();

}  // namespace sora
