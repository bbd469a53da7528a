// SPDX-License-Identifier: MIT
/* The few STM32Cube HAL declarations the sketch uses, so CI can compile it
 * without a vendor tree. Signatures as in stm32xxxx_hal_spi.h / _i2c.h /
 * _gpio.h; on a real board include "stm32f4xx_hal.h" (or your family's)
 * instead of this file. */
#ifndef SORA_EXAMPLE_STM32_HAL_STUB_H_
#define SORA_EXAMPLE_STM32_HAL_STUB_H_

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  HAL_OK = 0x00,
  HAL_ERROR = 0x01,
  HAL_BUSY = 0x02,
  HAL_TIMEOUT = 0x03
} HAL_StatusTypeDef;
typedef enum { GPIO_PIN_RESET = 0, GPIO_PIN_SET } GPIO_PinState;
typedef struct GPIO_TypeDef GPIO_TypeDef;
typedef struct SPI_HandleTypeDef SPI_HandleTypeDef;
typedef struct I2C_HandleTypeDef I2C_HandleTypeDef;
#define I2C_MEMADD_SIZE_8BIT 0x00000001U

HAL_StatusTypeDef HAL_SPI_Transmit(SPI_HandleTypeDef* hspi, uint8_t* pData, uint16_t Size,
                                   uint32_t Timeout);
HAL_StatusTypeDef HAL_SPI_Receive(SPI_HandleTypeDef* hspi, uint8_t* pData, uint16_t Size,
                                  uint32_t Timeout);
HAL_StatusTypeDef HAL_I2C_Master_Transmit(I2C_HandleTypeDef* hi2c, uint16_t DevAddress,
                                          uint8_t* pData, uint16_t Size, uint32_t Timeout);
HAL_StatusTypeDef HAL_I2C_Mem_Read(I2C_HandleTypeDef* hi2c, uint16_t DevAddress,
                                   uint16_t MemAddress, uint16_t MemAddSize, uint8_t* pData,
                                   uint16_t Size, uint32_t Timeout);
void HAL_GPIO_WritePin(GPIO_TypeDef* GPIOx, uint16_t GPIO_Pin, GPIO_PinState PinState);
void HAL_Delay(uint32_t Delay);

#ifdef __cplusplus
}
#endif

#endif
