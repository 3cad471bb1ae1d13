#include "latticeskin/cli/cli.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace latticeskin::cli {

bool is_help(const std::string& arg) {
    return arg == "--help" || arg == "-h";
}

int usage_error(const char* program, const std::string& message, const char* usage) {
    std::fprintf(stderr, "%s: %s\n%s", program, message.c_str(), usage);
    return exit_usage;
}

void line_buffer_stdout() {
    std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
}

int finish(const char* program, int code) {
    errno = 0;
    if (std::fflush(stdout) == 0 && std::ferror(stdout) == 0) return code;
    std::fprintf(stderr, "%s: writing the standard output failed: %s\n", program,
                 errno != 0 ? std::strerror(errno) : "an earlier write failed");
    return exit_failure;
}

Progress::Progress(std::string what, int total, std::FILE* stream)
    : what_(std::move(what)),
      total_(total),
      stream_(stream),
      terminal_(isatty(fileno(stream)) == 1) {}

void Progress::update(int done) {
    if (terminal_) {
        constexpr int width = 30;
        const int filled = done * width / total_;
        std::fprintf(stream_, "\r%s [%.*s%.*s] %d/%d", what_.c_str(), filled,
                     "##############################", width - filled,
                     "..............................", done, total_);
        if (done == total_) std::fprintf(stream_, "\n");
        std::fflush(stream_);
        return;
    }
    const int tenths = done * 10 / total_;
    if (tenths <= reported_tenths_) return;
    reported_tenths_ = tenths;
    std::fprintf(stream_, "%s: %d%% (%d/%d)\n", what_.c_str(), 100 * done / total_, done, total_);
}

}  // namespace latticeskin::cli
