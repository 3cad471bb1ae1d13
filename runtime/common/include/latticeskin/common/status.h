// Status and Result: how every latticeskin API reports failure.
//
// The runtime never lets an exception cross its API (engines build with -fno-exceptions), so a
// failing call returns a Status carrying a code and a message that names the file and the
// element at fault, e.g. "model.gltf: accessors[12]: byteOffset 96 + 48 bytes exceeds
// bufferView 3 (length 120)". Success costs nothing: an ok Status holds an empty string.
#pragma once

#include <cassert>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "latticeskin/common/memory.h"

namespace latticeskin {

enum class StatusCode : std::uint8_t {
    ok = 0,
    invalid_argument,  // the caller passed something the function cannot work with
    invalid_data,      // a file or asset is malformed, inconsistent or out of range
    io_error,          // a file could not be opened, read or written
    unsupported,       // valid input that uses a feature we do not implement
    not_converged,     // an iterative method did not reach its tolerance
    out_of_memory,     // a declared size exceeds what we agree to allocate
    unavailable,       // a required runtime facility (e.g. a GL version) is missing
};

const char* to_string(StatusCode code);

class [[nodiscard]] Status {
public:
    Status() = default;
    Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {
        assert(code != StatusCode::ok);
    }

    bool ok() const { return code_ == StatusCode::ok; }
    explicit operator bool() const { return ok(); }
    StatusCode code() const { return code_; }
    const std::string& message() const { return message_; }

    // Prefix the message with a context ("file.gltf: " or "meshes[2]: "), so that a function
    // deep in a loader can report just the element and each caller adds where it was.
    Status& with_context(std::string_view context);

private:
    StatusCode code_ = StatusCode::ok;
    std::string message_;
};

// printf-style message building, so error sites stay one line long.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
// The same into the library's own String (latticeskin/common/memory.h): for text the runtime
// keeps or builds on success (shader sources, GL descriptions), which comes from
// latticeskin_allocate like all its memory.
String format_text(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// Shorthands for the common codes.
Status invalid_argument(std::string message);
Status invalid_data(std::string message);
Status io_error(std::string message);
Status unsupported(std::string message);

// A value or the Status explaining why there is none.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
    Result(Status status) : status_(std::move(status)) { assert(!status_.ok()); }  // NOLINT

    bool ok() const { return value_.has_value(); }
    explicit operator bool() const { return ok(); }
    const Status& status() const { return status_; }

    T& value() & {
        assert(ok());
        return *value_;
    }
    const T& value() const& {
        assert(ok());
        return *value_;
    }
    T&& value() && {
        assert(ok());
        return std::move(*value_);
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

private:
    std::optional<T> value_;
    Status status_;
};

}  // namespace latticeskin

// Return early from a function returning Status (or Result) when an expression fails.
#define LATTICESKIN_RETURN_IF_ERROR(expr)                          \
    do {                                                           \
        ::latticeskin::Status latticeskin_status_ = (expr);        \
        if (!latticeskin_status_.ok()) return latticeskin_status_; \
    } while (0)
