// libFuzzer target for the SBD decoders (server/serving/wire/sbd.h). Every input goes to both
// decoders; neither may crash or trip ASan/UBSan. When a decoder accepts the input, the message
// must re-encode to exactly the same bytes (the encoding is canonical) and decode again to an equal
// message; anything else aborts. Each input is also tried with its last two bytes replaced by the
// correct CRC, so that the fuzzer reaches the field checks behind the CRC without a seed corpus.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "server/serving/wire/crc.h"
#include "server/serving/wire/sbd.h"

namespace {

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "sbd_fuzz: %s\n", what);
  std::abort();
}

template <typename Decode, typename Encode>
void RoundTrip(std::string_view bytes, Decode decode, Encode encode) {
  auto first = decode(bytes);
  if (!first.ok()) return;
  auto encoded = encode(*first);
  if (!encoded.ok()) Fail("accepted message does not re-encode");
  if (*encoded != bytes) Fail("re-encoded bytes differ from the accepted input");
  auto second = decode(*encoded);
  if (!second.ok()) Fail("re-encoded message does not decode");
  if (!(*second == *first)) Fail("second decode differs from the first");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  RoundTrip(bytes, hh::wire::DecodeHeadingSchedule, hh::wire::EncodeHeadingSchedule);
  RoundTrip(bytes, hh::wire::DecodePositionReport, hh::wire::EncodePositionReport);
  if (size >= 2) {
    std::string fixed(bytes);
    const uint16_t crc = hh::wire::Crc16CcittFalse(bytes.substr(0, size - 2));
    fixed[size - 2] = static_cast<char>(crc & 0xFF);
    fixed[size - 1] = static_cast<char>(crc >> 8);
    RoundTrip(fixed, hh::wire::DecodeHeadingSchedule, hh::wire::EncodeHeadingSchedule);
    RoundTrip(fixed, hh::wire::DecodePositionReport, hh::wire::EncodePositionReport);
  }
  return 0;
}
