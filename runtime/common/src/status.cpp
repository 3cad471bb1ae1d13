#include "latticeskin/common/status.h"

#include <cstdarg>
#include <cstdio>

#include "latticeskin/common/log.h"

namespace latticeskin {

const char* to_string(StatusCode code) {
    switch (code) {
        case StatusCode::ok: return "ok";
        case StatusCode::invalid_argument: return "invalid argument";
        case StatusCode::invalid_data: return "invalid data";
        case StatusCode::io_error: return "I/O error";
        case StatusCode::unsupported: return "unsupported";
        case StatusCode::not_converged: return "not converged";
        case StatusCode::out_of_memory: return "out of memory";
        case StatusCode::unavailable: return "unavailable";
    }
    return "unknown";
}

const char* to_string(LogLevel level) {
    switch (level) {
        case LogLevel::info: return "info";
        case LogLevel::warning: return "warning";
        case LogLevel::error: return "error";
    }
    return "unknown";
}

Status& Status::with_context(std::string_view context) {
    if (!ok()) message_.insert(0, context);
    return *this;
}

namespace {

template <class Text>
Text format_as(const char* fmt, va_list args) {
    va_list copy;
    va_copy(copy, args);
    const int length = std::vsnprintf(nullptr, 0, fmt, copy);
    va_end(copy);
    Text text;
    if (length > 0) {
        text.resize(static_cast<std::size_t>(length));
        std::vsnprintf(text.data(), text.size() + 1, fmt, args);
    }
    return text;
}

}  // namespace

std::string format(const char* fmt, ...) {
    va_list args;
    va_start(args, fmt);
    std::string text = format_as<std::string>(fmt, args);
    va_end(args);
    return text;
}

String format_text(const char* fmt, ...) {
    va_list args;
    va_start(args, fmt);
    String text = format_as<String>(fmt, args);
    va_end(args);
    return text;
}

Status invalid_argument(std::string message) {
    return Status(StatusCode::invalid_argument, std::move(message));
}
Status invalid_data(std::string message) {
    return Status(StatusCode::invalid_data, std::move(message));
}
Status io_error(std::string message) {
    return Status(StatusCode::io_error, std::move(message));
}
Status unsupported(std::string message) {
    return Status(StatusCode::unsupported, std::move(message));
}

}  // namespace latticeskin
