// What latticeskin's binary files (lattice + LTT files, bake files) share: little-endian
// encoding, and one framing —
//   header (32 bytes): magic (8 bytes), u32 version, u32 reserved (0),
//                      u64 payload byte count, u64 FNV-1a 64 checksum of the payload
//   payload
// so that truncation, trailing bytes, corruption and version mismatch are caught in one place
// with one set of messages, each starting with the file's name.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin {

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes);

class ByteWriter {
public:
    void u8(std::uint8_t v) { bytes_.push_back(v); }
    void u32(std::uint32_t v);
    void u64(std::uint64_t v);
    void f32(float v);
    void f64(double v);
    void bytes(std::span<const std::uint8_t> data) {
        bytes_.insert(bytes_.end(), data.begin(), data.end());
    }
    // Little-endian 1-, 2-, 4- or 8-byte scalars (integers or floats), back to back: one copy on a
    // little-endian machine.
    template <class T>
    void scalars(std::span<const T> values);
    // u32 byte count, then the bytes.
    void string(std::string_view text);
    const Vector<std::uint8_t>& data() const { return bytes_; }
    Vector<std::uint8_t> take() { return std::move(bytes_); }

private:
    Vector<std::uint8_t> bytes_;
};

// Reads little-endian values; reading past the end returns zeros and sets overrun(), so a
// loader checks once after a group of reads (and sizes before it allocates).
class ByteReader {
public:
    explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
    std::uint8_t u8();
    std::uint32_t u32();
    std::uint64_t u64();
    float f32();
    double f64();
    // Fills `out` with little-endian scalars (as ByteWriter::scalars wrote them); zeros and
    // overrun() when fewer bytes remain.
    template <class T>
    void scalars(std::span<T> out);
    // A string as ByteWriter::string wrote it; empty and overrun() when its bytes are missing.
    String string();
    std::size_t remaining() const { return overrun_ ? 0 : bytes_.size() - at_; }
    bool overrun() const { return overrun_; }

private:
    bool take(std::size_t n);
    std::span<const std::uint8_t> bytes_;
    std::size_t at_ = 0;
    bool overrun_ = false;
};

template <class T>
void ByteWriter::scalars(std::span<const T> values) {
    static_assert(std::is_arithmetic_v<T> &&
                  (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8));
    const std::size_t at = bytes_.size();
    bytes_.resize(at + values.size_bytes());
    if constexpr (std::endian::native == std::endian::little) {
        if (!values.empty()) std::memcpy(bytes_.data() + at, values.data(), values.size_bytes());
    } else {
        for (std::size_t i = 0; i < values.size(); ++i) {
            std::array<std::uint8_t, sizeof(T)> b;
            std::memcpy(b.data(), &values[i], sizeof(T));
            for (std::size_t k = 0; k < sizeof(T); ++k)
                bytes_[at + i * sizeof(T) + k] = b[sizeof(T) - 1 - k];
        }
    }
}

template <class T>
void ByteReader::scalars(std::span<T> out) {
    static_assert(std::is_arithmetic_v<T> &&
                  (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8));
    if (!take(out.size_bytes())) {
        std::fill(out.begin(), out.end(), T(0));
        return;
    }
    if constexpr (std::endian::native == std::endian::little) {
        if (!out.empty()) std::memcpy(out.data(), bytes_.data() + at_, out.size_bytes());
    } else {
        for (std::size_t i = 0; i < out.size(); ++i) {
            std::array<std::uint8_t, sizeof(T)> b;
            for (std::size_t k = 0; k < sizeof(T); ++k)
                b[k] = bytes_[at_ + i * sizeof(T) + sizeof(T) - 1 - k];
            std::memcpy(&out[i], b.data(), sizeof(T));
        }
    }
    at_ += out.size_bytes();
}

using FileMagic = std::array<char, 8>;
inline constexpr std::size_t file_header_size = 32;

// A framed file around `payload`.
Vector<std::uint8_t> frame_file(const FileMagic& magic, std::uint32_t version,
                                std::span<const std::uint8_t> payload);

// The payload of a framed file, after checking size, magic ("not a latticeskin <kind> file"),
// version, reserved field, declared length and checksum. `name` prefixes every message.
Result<std::span<const std::uint8_t>> unframe_file(std::span<const std::uint8_t> bytes,
                                                   std::string_view name, const FileMagic& magic,
                                                   std::uint32_t version, std::string_view kind);

// The same for a reader of every version from oldest to newest: the payload and the version the
// file declares.
struct FramedPayload {
    std::span<const std::uint8_t> payload;
    std::uint32_t version = 0;
};
Result<FramedPayload> unframe_file(std::span<const std::uint8_t> bytes, std::string_view name,
                                   const FileMagic& magic, std::uint32_t oldest_version,
                                   std::uint32_t newest_version, std::string_view kind);

// Whole-file I/O with messages naming the path; read_file refuses files above max_bytes
// ("larger than any <kind> file") before allocating.
Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
Result<Vector<std::uint8_t>> read_file(const std::filesystem::path& path, std::uint64_t max_bytes,
                                       std::string_view kind);

}  // namespace latticeskin
