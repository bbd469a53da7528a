// SPDX-License-Identifier: MIT
// sora link check — a minimal pipeline firmware: a platform SPI device whose
// bytes come from volatile memory (so nothing folds away), a delay that does
// nothing, and GyroPipeline<Driver, Integrator> over SpiRegisterBus. The
// lc_pipeline_* entry points are the calls a main loop makes: start() once,
// poll() or poll(timestamp_ns) per tick.
#pragma once

#include "lc_common.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/pipeline.hpp"

namespace sora_lc {

// Every byte sent reaches volatile memory (the header through the received
// bytes, a write's payload through g_out), so no framing folds away.
class VolatileSpi final : public sora::port::SpiDevice {
  sora::Status do_transact(sora::port::ConstByteSpan header, sora::port::ConstByteSpan tx,
                           sora::port::ByteSpan rx) override {
    std::int32_t sent = header[0];
    for (const std::uint8_t b : tx) sent ^= b;
    if (!tx.empty()) g_out = sent;
    for (std::size_t i = 0; i < rx.size(); ++i) {
      rx[i] = static_cast<std::uint8_t>(g_in[i & 7] ^ sent);
    }
    return g_in[0] == 0 ? sora::Status::ok : sora::Status::unavailable;
  }
};

class NoDelay final : public sora::port::Delay {
  void do_delay_us(std::uint32_t us) override { g_out = static_cast<std::int32_t>(us); }
};

}  // namespace sora_lc

// One root per call so the stack report names each: start, poll, timed poll.
#define SORA_LC_PIPELINE_ROOTS(tag, Driver, Integrator)                                        \
  SORA_LC_ROOT sora::Status lc_pipeline_start_##tag(                                           \
      sora::port::GyroPipeline<Driver, Integrator>& p, const sora::port::GyroCalibration& c) { \
    return p.start(c);                                                                         \
  }                                                                                            \
  SORA_LC_ROOT sora::Status lc_pipeline_poll_##tag(                                            \
      sora::port::GyroPipeline<Driver, Integrator>& p) {                                       \
    return p.poll();                                                                           \
  }                                                                                            \
  SORA_LC_ROOT sora::Status lc_pipeline_poll_timed_##tag(                                      \
      sora::port::GyroPipeline<Driver, Integrator>& p, std::uint64_t now_ns) {                 \
    return p.poll(now_ns);                                                                     \
  }
