#include "glb.h"
#include "latticeskin/common/memory.h"

#include <cstring>

namespace latticeskin::gltf {

namespace {

constexpr std::uint32_t kMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;   // "BIN\0"

std::uint32_t read_u32(const std::uint8_t* at) {
    std::uint32_t value;
    std::memcpy(&value, at, sizeof(value));
    return value;
}

}  // namespace

bool is_glb(std::span<const std::uint8_t> bytes) {
    return bytes.size() >= 4 && read_u32(bytes.data()) == kMagic;
}

Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 20)
        return invalid_data(format("GLB of %zu bytes is too short", bytes.size()));
    const std::uint32_t version = read_u32(bytes.data() + 4);
    const std::uint32_t length = read_u32(bytes.data() + 8);
    if (version != 2)
        return unsupported(format("GLB container version %u (only 2 is supported)", version));
    if (length > bytes.size() || length < 20) {
        return invalid_data(
            format("GLB header declares %u bytes, the file has %zu", length, bytes.size()));
    }
    const std::uint32_t json_length = read_u32(bytes.data() + 12);
    const std::uint32_t json_type = read_u32(bytes.data() + 16);
    if (json_type != kJsonChunk) {
        return invalid_data(format("GLB: the first chunk has type 0x%08X, not JSON (0x%08X)",
                                   json_type, kJsonChunk));
    }
    if (std::uint64_t(json_length) > length - 20) {
        return invalid_data(
            format("GLB: JSON chunk of %u bytes exceeds the %u-byte file", json_length, length));
    }
    GlbChunks chunks;
    chunks.json = std::string_view(reinterpret_cast<const char*>(bytes.data() + 20), json_length);
    // Chunks start 4-byte aligned; unknown chunk types after the first two are ignored.
    const std::uint64_t next = 20 + ((std::uint64_t(json_length) + 3) & ~std::uint64_t(3));
    if (next + 8 <= length) {
        const std::uint32_t bin_length = read_u32(bytes.data() + next);
        const std::uint32_t bin_type = read_u32(bytes.data() + next + 4);
        if (bin_type == kBinChunk) {
            if (next + 8 + bin_length > length) {
                return invalid_data(format("GLB: BIN chunk of %u bytes exceeds the %u-byte file",
                                           bin_length, length));
            }
            chunks.bin = bytes.subspan(std::size_t(next + 8), bin_length);
        }
    }
    return chunks;
}

Vector<std::uint8_t> make_glb(std::string_view json, std::span<const std::uint8_t> bin) {
    const std::uint32_t json_padded =
        static_cast<std::uint32_t>((json.size() + 3) & ~std::size_t(3));
    const std::uint32_t bin_padded = static_cast<std::uint32_t>((bin.size() + 3) & ~std::size_t(3));
    const std::uint32_t total = 12 + 8 + json_padded + (bin.empty() ? 0 : 8 + bin_padded);
    Vector<std::uint8_t> out(total, 0);
    std::uint8_t* at = out.data();
    const auto put_u32 = [&at](std::uint32_t value) {
        std::memcpy(at, &value, sizeof(value));
        at += sizeof(value);
    };
    put_u32(kMagic);
    put_u32(2);
    put_u32(total);
    put_u32(json_padded);
    put_u32(kJsonChunk);
    std::memcpy(at, json.data(), json.size());
    std::memset(at + json.size(), ' ', json_padded - json.size());
    at += json_padded;
    if (!bin.empty()) {
        put_u32(bin_padded);
        put_u32(kBinChunk);
        std::memcpy(at, bin.data(), bin.size());
    }
    return out;
}

}  // namespace latticeskin::gltf
