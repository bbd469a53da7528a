// SPDX-License-Identifier: MIT
// Sketch: sora on an STM32 with the Cube HAL. The platform code is the two
// small classes below (SPI with a GPIO chip select held across a Transmit of
// the header and a Transmit or Receive of the payload, I2C via Mem_Read for
// the repeated start); everything else is sora. Compiled in CI against
// stm32_hal_stub.h; on a board, include your family's HAL header.
#include "stm32_hal_stub.h"

#include "sora/integrator.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/pipeline.hpp"

namespace {

using namespace sora;
using namespace sora::port;

constexpr std::uint32_t kTimeoutMs = 5;

Status from_hal(HAL_StatusTypeDef s) {
  switch (s) {
    case HAL_OK:
      return Status::ok;
    case HAL_TIMEOUT:
      return Status::deadline_exceeded;
    case HAL_BUSY:
    case HAL_ERROR:
      return Status::unavailable;  // includes I2C NACK (HAL_I2C_ERROR_AF)
  }
  return Status::unavailable;
}

class HalSpi final : public SpiDevice {
 public:
  HalSpi(SPI_HandleTypeDef* spi, GPIO_TypeDef* cs_port, std::uint16_t cs_pin)
      : spi_(spi), cs_port_(cs_port), cs_pin_(cs_pin) {}

 private:
  // Chip select stays low from the header to the payload's last byte. The
  // HAL's Transmit takes a non-const pointer but only reads it. Receive in
  // full-duplex master mode clocks out the rx buffer's old contents as MOSI:
  // allowed, MOSI is don't-care during read data (SpiDevice::transact).
  // Payloads are at most 64 bytes (RegisterBus::max_burst), so the HAL's
  // 16-bit sizes hold them.
  Status do_transact(ConstByteSpan header, ConstByteSpan tx, ByteSpan rx) override {
    HAL_GPIO_WritePin(cs_port_, cs_pin_, GPIO_PIN_RESET);
    HAL_StatusTypeDef s = HAL_SPI_Transmit(spi_, const_cast<std::uint8_t*>(header.data()),
                                           static_cast<std::uint16_t>(header.size()), kTimeoutMs);
    if (s == HAL_OK) {
      s = rx.empty()
              ? HAL_SPI_Transmit(spi_, const_cast<std::uint8_t*>(tx.data()),
                                 static_cast<std::uint16_t>(tx.size()), kTimeoutMs)
              : HAL_SPI_Receive(spi_, rx.data(), static_cast<std::uint16_t>(rx.size()), kTimeoutMs);
    }
    HAL_GPIO_WritePin(cs_port_, cs_pin_, GPIO_PIN_SET);
    return from_hal(s);
  }
  SPI_HandleTypeDef* spi_;
  GPIO_TypeDef* cs_port_;
  std::uint16_t cs_pin_;
};

class HalI2c final : public I2cDevice {
 public:
  explicit HalI2c(I2C_HandleTypeDef* i2c) : i2c_(i2c) {}

 private:
  Status do_write_read(std::uint8_t address_7bit, ConstByteSpan tx, ByteSpan rx) override {
    const auto dev = static_cast<std::uint16_t>(address_7bit << 1);  // the HAL wants 8-bit form
    if (rx.empty()) {
      // Master_Transmit takes a non-const pointer but only reads it.
      return from_hal(HAL_I2C_Master_Transmit(i2c_, dev, const_cast<std::uint8_t*>(tx.data()),
                                              static_cast<std::uint16_t>(tx.size()), kTimeoutMs));
    }
    if (tx.size() != 1) return Status::invalid_argument;  // sora reads send one sub-address byte
    return from_hal(HAL_I2C_Mem_Read(i2c_, dev, tx[0], I2C_MEMADD_SIZE_8BIT, rx.data(),
                                     static_cast<std::uint16_t>(rx.size()), kTimeoutMs));
  }
  I2C_HandleTypeDef* i2c_;
};

class HalDelay final : public Delay {
  void do_delay_us(std::uint32_t us) override { HAL_Delay((us + 999u) / 1000u); }
};

}  // namespace

// What the firmware's main() would do (hspi1 / GPIOA pin 4 from CubeMX).
extern "C" int sora_sketch_main(SPI_HandleTypeDef* hspi1, GPIO_TypeDef* gpioa) {
  static HalSpi spi(hspi1, gpioa, 1u << 4);
  static HalDelay delay;
  static SpiRegisterBus bus(spi);
  static Icm42688 gyro(bus, delay);
  static SoraIntegrator<float> attitude;
  static GyroPipeline<Icm42688, SoraIntegrator<float>> pipeline(gyro, attitude);

  constexpr Icm42688Config config{Icm42688FullScale::dps2000, Icm42688Odr::hz1000, true};
  static_assert(is_valid(config));
  if (gyro.probe().status != Status::ok) return 1;
  if (gyro.reset() != Status::ok || gyro.configure(config) != Status::ok) return 2;
  if (pipeline.start() != Status::ok) return 3;
  for (;;) {
    const Status s = pipeline.poll();  // e.g. from the FIFO watermark interrupt
    if (s != Status::ok && s != Status::data_loss) return 4;
  }
}

// The I2C flavour is the same with: static HalI2c i2c(&hi2c1);
// static I2cRegisterBus bus(i2c, I2cAddress::seven_bit<0x68>());
extern "C" int sora_sketch_i2c_probe(I2C_HandleTypeDef* hi2c1) {
  static HalI2c i2c(hi2c1);
  static HalDelay delay;
  static I2cRegisterBus bus(i2c, I2cAddress::seven_bit<icm42688::i2c_address_ad0_low>());
  static Icm42688 gyro(bus, delay);
  return gyro.probe().status == Status::ok ? 0 : 1;
}
