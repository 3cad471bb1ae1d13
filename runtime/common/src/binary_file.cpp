#include "latticeskin/common/binary_file.h"
#include "latticeskin/common/memory.h"

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

namespace latticeskin {

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
    std::uint64_t hash = 14695981039346656037ull;
    for (const std::uint8_t b : bytes) {
        hash ^= b;
        hash *= 1099511628211ull;
    }
    return hash;
}

void ByteWriter::u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
        bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void ByteWriter::u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
        bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void ByteWriter::f32(float v) {
    u32(std::bit_cast<std::uint32_t>(v));
}
void ByteWriter::f64(double v) {
    u64(std::bit_cast<std::uint64_t>(v));
}

void ByteWriter::string(std::string_view text) {
    u32(static_cast<std::uint32_t>(text.size()));
    bytes_.insert(bytes_.end(), text.begin(), text.end());
}

String ByteReader::string() {
    const std::uint32_t size = u32();
    if (!take(size)) return {};
    String text(reinterpret_cast<const char*>(bytes_.data() + at_), size);
    at_ += size;
    return text;
}

bool ByteReader::take(std::size_t n) {
    if (overrun_ || bytes_.size() - at_ < n) {
        overrun_ = true;
        return false;
    }
    return true;
}
std::uint8_t ByteReader::u8() {
    return take(1) ? bytes_[at_++] : 0;
}
std::uint32_t ByteReader::u32() {
    if (!take(4)) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
        v |= std::uint32_t(bytes_[at_ + i]) << (8 * i);
    at_ += 4;
    return v;
}
std::uint64_t ByteReader::u64() {
    if (!take(8)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v |= std::uint64_t(bytes_[at_ + i]) << (8 * i);
    at_ += 8;
    return v;
}
float ByteReader::f32() {
    return std::bit_cast<float>(u32());
}
double ByteReader::f64() {
    return std::bit_cast<double>(u64());
}

Vector<std::uint8_t> frame_file(const FileMagic& magic, std::uint32_t version,
                                std::span<const std::uint8_t> payload) {
    ByteWriter file;
    for (const char c : magic)
        file.u8(static_cast<std::uint8_t>(c));
    file.u32(version);
    file.u32(0);
    file.u64(payload.size());
    file.u64(fnv1a64(payload));
    file.bytes(payload);
    return file.take();
}

namespace {

Status file_error(StatusCode code, std::string_view name, const std::string& message) {
    return Status(code, std::string(name) + ": " + message);
}

}  // namespace

Result<std::span<const std::uint8_t>> unframe_file(std::span<const std::uint8_t> bytes,
                                                   std::string_view name, const FileMagic& magic,
                                                   std::uint32_t version, std::string_view kind) {
    Result<FramedPayload> framed = unframe_file(bytes, name, magic, version, version, kind);
    if (!framed) return framed.status();
    return framed->payload;
}

Result<FramedPayload> unframe_file(std::span<const std::uint8_t> bytes, std::string_view name,
                                   const FileMagic& magic, std::uint32_t oldest_version,
                                   std::uint32_t newest_version, std::string_view kind) {
    const std::string what(kind);
    if (bytes.size() < file_header_size) {
        return file_error(StatusCode::invalid_data, name,
                          format("truncated: %zu bytes, shorter than the %zu-byte header",
                                 bytes.size(), file_header_size));
    }
    if (std::memcmp(bytes.data(), magic.data(), magic.size()) != 0) {
        return file_error(StatusCode::invalid_data, name,
                          format("not a latticeskin %s file (bad magic)", what.c_str()));
    }
    ByteReader header(bytes.subspan(magic.size()));
    const std::uint32_t found_version = header.u32();
    const std::uint32_t reserved = header.u32();
    const std::uint64_t payload_size = header.u64();
    const std::uint64_t checksum = header.u64();
    if (found_version < oldest_version || found_version > newest_version) {
        const std::string readable =
            oldest_version == newest_version
                ? format("version %u", newest_version)
                : format("versions %u to %u", oldest_version, newest_version);
        return file_error(StatusCode::unsupported, name,
                          format("unsupported %s file version %u (this build reads %s)",
                                 what.c_str(), found_version, readable.c_str()));
    }
    if (reserved != 0) {
        return file_error(StatusCode::invalid_data, name,
                          format("reserved header field is %u, not 0", reserved));
    }
    const std::size_t present = bytes.size() - file_header_size;
    if (payload_size > present) {
        return file_error(StatusCode::invalid_data, name,
                          format("truncated: the header declares %llu payload bytes, %zu present",
                                 static_cast<unsigned long long>(payload_size), present));
    }
    if (payload_size < present) {
        return file_error(StatusCode::invalid_data, name,
                          format("%llu unexpected bytes after the payload",
                                 static_cast<unsigned long long>(present - payload_size)));
    }
    const std::span<const std::uint8_t> payload = bytes.subspan(file_header_size);
    const std::uint64_t actual = fnv1a64(payload);
    if (actual != checksum) {
        return file_error(StatusCode::invalid_data, name,
                          format("checksum mismatch: the payload hashes to %016llx, the header "
                                 "says %016llx (corrupted file)",
                                 static_cast<unsigned long long>(actual),
                                 static_cast<unsigned long long>(checksum)));
    }
    return FramedPayload{payload, found_version};
}

Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
    const std::string name = path.string();
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(name.c_str(), "wb"),
                                                         std::fclose);
    if (!file) {
        return io_error(
            format("%s: cannot open for writing: %s", name.c_str(), std::strerror(errno)));
    }
    if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() ||
        std::fclose(file.release()) != 0) {
        return io_error(format("%s: write failed: %s", name.c_str(), std::strerror(errno)));
    }
    return {};
}

Result<Vector<std::uint8_t>> read_file(const std::filesystem::path& path, std::uint64_t max_bytes,
                                       std::string_view kind) {
    const std::string name = path.string();
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (error) {
        return io_error(format("%s: cannot read: %s", name.c_str(), error.message().c_str()));
    }
    if (size > max_bytes) {
        return file_error(
            StatusCode::invalid_data, name,
            format("%ju bytes is larger than any %s file (at most %llu)", size,
                   std::string(kind).c_str(), static_cast<unsigned long long>(max_bytes)));
    }
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(name.c_str(), "rb"),
                                                         std::fclose);
    if (!file) return io_error(format("%s: cannot open: %s", name.c_str(), std::strerror(errno)));
    Vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    if (std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) {
        return io_error(format("%s: read failed", name.c_str()));
    }
    return bytes;
}

}  // namespace latticeskin
