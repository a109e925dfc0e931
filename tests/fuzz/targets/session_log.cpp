// Navigation session logs (core/guidance/navigation session_log.cpp), as `trident replay` reads them.
#include "fuzz_support.hpp"
#include "trident/navigation/session_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = trident::fuzz::writeFile("session.jsonl", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)trident::navigation::readSessionLog(file); });
    return 0;
}
