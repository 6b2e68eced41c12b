// libFuzzer target: the layer-file loader (sss-fit --layers). Any input gives a validated layer
// stack or a one-line sss::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "sss/diffusion.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const sss::LayerStack s = sss::parse_layer_file_text(text, "fuzz.json");
        fuzz::require(!s.layers.empty(), "an empty layer stack was accepted");
    } catch (const sss::Error& e) {
        fuzz::require_one_line(e.what());
    }
    return 0;
}
