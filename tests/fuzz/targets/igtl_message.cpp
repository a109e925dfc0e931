// OpenIGTLink messages as core/platform/igt's client decodes them (igtl_codec.cpp): the bytes as one message, and as
// a stream fed in pieces (the piece sizes are taken from the first byte). A ProtocolError is the decoder's
// refusal. The server reads what clients send only to discard it (server.cpp drain()): nothing to decode.
#include <algorithm>

#include "fuzz_support.hpp"
#include "trident/igt/igtl_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace igt = trident::igt;
    const auto bytes = trident::fuzz::asText(data, size);
    try {
        (void)igt::decodeMessage(bytes);
    } catch (const igt::ProtocolError&) {
    }
    try {
        igt::StreamDecoder decoder;
        const std::size_t piece = size == 0 ? 1 : 1 + data[0] % 97;
        for (std::size_t at = 0; at < size; at += piece) {
            decoder.feed(bytes.data() + at, std::min(piece, size - at));
            while (decoder.next()) {
            }
        }
    } catch (const igt::ProtocolError&) {
    }
    return 0;
}
