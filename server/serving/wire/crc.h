// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0x0000), the checksum
// trailer of the SBD messages in sbd.h.
//
// Contract: Crc16CcittFalse("123456789") == 0x29B1 (the catalogue check value) and
// Crc16CcittFalse("") == 0xFFFF. Detects every single-bit error and every burst of <= 16 bits.
// Pure function, no allocation, defined for any input (including embedded NUL bytes).
#ifndef HITCHHIKE_SERVER_SERVING_WIRE_CRC_H_
#define HITCHHIKE_SERVER_SERVING_WIRE_CRC_H_

#include <cstdint>
#include <string_view>

namespace hh::wire {

uint16_t Crc16CcittFalse(std::string_view bytes);

}  // namespace hh::wire

#endif  // HITCHHIKE_SERVER_SERVING_WIRE_CRC_H_
