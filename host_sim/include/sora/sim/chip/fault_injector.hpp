// SPDX-License-Identifier: MIT
// sora::sim::chip — a fault-injection layer in front of any chip model.
//
// FaultInjector is itself a port::SpiDevice and port::I2cDevice: put the
// firmware's bus on it instead of on the model. Transactions are numbered
// from 0 in the order they reach this layer. Faults (several may be armed;
// at most max_faults of them):
//   fail_transaction(i, s)   transaction i returns s without reaching the
//                            chip (s = unavailable is a NACK / bus error,
//                            deadline_exceeded a bus timeout)
//   fail_from(i, s)          every transaction from i on (a dead bus)
//   nack_register(r)         every transaction whose first register is r
//                            returns unavailable without reaching the chip
//   corrupt_byte(i, k, m)    data byte k of transaction i (read: as it
//                            returns; write: as the chip receives it) is
//                            XOR-ed with m; the status stays ok, as on a
//                            real wire
//   cut_short(i, n)          transaction i moves only its first n data
//                            bytes (the chip sees those, a read's output
//                            past them is left as it was) and returns
//                            data_loss; n = 0 never reaches the chip
//   reset_chip_before(i)     the chip power-on resets just before
//                            transaction i (a brown-out mid-stream)
//   stall_data_ready(a, b)   no sample lands on the chip in [a, b) ns
// Heap-free, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sora/port/bus.hpp"
#include "sora/sim/chip/chip_model.hpp"
#include "sora/status.hpp"

namespace sora::sim::chip {

class FaultInjector final : public port::SpiDevice, public port::I2cDevice {
 public:
  static constexpr std::size_t max_faults = 16;

  explicit FaultInjector(ChipModel& chip) : chip_(chip) {}

  /// Each arming call returns false (nothing armed) when max_faults are armed.
  bool fail_transaction(std::uint64_t index, Status status = Status::unavailable) {
    return arm({Kind::fail_one, index, 0, 0, 0, status});
  }
  bool fail_from(std::uint64_t index, Status status = Status::unavailable) {
    return arm({Kind::fail_from, index, 0, 0, 0, status});
  }
  bool nack_register(std::uint8_t reg) {
    return arm({Kind::nack_register, 0, reg, 0, 0, Status::unavailable});
  }
  bool corrupt_byte(std::uint64_t index, std::size_t data_byte, std::uint8_t xor_mask) {
    return arm({Kind::corrupt, index, 0, data_byte, xor_mask, Status::ok});
  }
  bool cut_short(std::uint64_t index, std::size_t data_bytes) {
    return arm({Kind::cut, index, 0, data_bytes, 0, Status::data_loss});
  }
  bool reset_chip_before(std::uint64_t index) {
    return arm({Kind::reset, index, 0, 0, 0, Status::ok});
  }
  void stall_data_ready(std::uint64_t from_ns, std::uint64_t until_ns) {
    chip_.stall_data_ready(from_ns, until_ns);
  }
  void clear() { count_ = 0; }

  /// Transactions that reached this layer.
  std::uint64_t transactions() const { return next_index_; }
  /// Faults that fired (a fail_from counts once per failed transaction).
  std::uint64_t faults_fired() const { return fired_; }

 private:
  enum class Kind : std::uint8_t { fail_one, fail_from, nack_register, corrupt, cut, reset };
  struct Fault {
    Kind kind;
    std::uint64_t index;
    std::uint8_t reg;
    std::size_t data_byte;
    std::uint8_t xor_mask;
    Status status;
  };

  bool arm(const Fault& f) {
    if (count_ >= max_faults) return false;
    faults_[count_++] = f;
    return true;
  }
  /// Applies resets and decides failure for transaction `index` addressing
  /// `reg`; returns ok to let it through.
  Status before(std::uint64_t index, std::uint8_t reg);
  /// XORs the armed corruptions of transaction `index` into data[0..n),
  /// data[0] being the transaction's data byte first_data_byte.
  void corrupt(std::uint64_t index, std::uint8_t* data, std::size_t n, std::size_t first_data_byte);
  bool corrupts(std::uint64_t index) const;
  /// Data bytes transaction `index` may move (n, or less if it is cut short).
  std::size_t cut_to(std::uint64_t index, std::size_t n);

  Status do_transact(port::ConstByteSpan header, port::ConstByteSpan tx_payload,
                     port::ByteSpan rx_payload) override;
  Status do_write_read(std::uint8_t address_7bit, port::ConstByteSpan tx,
                       port::ByteSpan rx) override;

  ChipModel& chip_;
  Fault faults_[max_faults] = {};
  std::size_t count_ = 0;
  std::uint64_t next_index_ = 0;
  std::uint64_t fired_ = 0;
};

}  // namespace sora::sim::chip
