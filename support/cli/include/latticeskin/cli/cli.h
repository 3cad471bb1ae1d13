// What every command-line program of the project (latticeskin-inspect, -bake, -bench,
// -turntable, -viewer) shares: its exit statuses, and progress on stderr.
#pragma once

#include <cstdio>
#include <string>

namespace latticeskin::cli {

inline constexpr int exit_success = 0;
inline constexpr int exit_failure = 1;  // it could not do what was asked (a file it refuses, ...)
inline constexpr int exit_usage = 2;    // a bad command line

// The last line of every usage text (a macro, so that a usage text can stay one literal).
#define LATTICESKIN_CLI_EXIT_STATUS_HELP \
    "Exit status: 0 on success, 1 on failure (a message on stderr), 2 for a bad command line.\n"

// "--help" or "-h".
bool is_help(const std::string& arg);

// Prints "<program>: <message>" and the usage text on stderr; returns exit_usage.
int usage_error(const char* program, const std::string& message, const char* usage);

// Makes stdout line-buffered, so that a log taking stdout and stderr together (`> log 2>&1`)
// keeps their lines in the order they were printed.
void line_buffer_stdout();

// A program's last step: flushes stdout. Where that fails (a full disk, a closed pipe) the lines
// were lost, so it prints "<program>: writing the standard output failed: <reason>" on stderr and
// returns exit_failure; otherwise it returns `code`.
int finish(const char* program, int code);

// Progress of `total` steps on `stream`: a bar redrawn in place ("\r") when the stream is a
// terminal; otherwise (a log, a pipe) a plain line each time another tenth is done, so that logs
// never hold carriage returns.
class Progress {
public:
    // what: e.g. "latticeskin-turntable: frames". total > 0.
    Progress(std::string what, int total, std::FILE* stream = stderr);
    // done: steps finished so far (1..total, increasing).
    void update(int done);

private:
    std::string what_;
    int total_;
    std::FILE* stream_;
    bool terminal_;
    int reported_tenths_ = 0;
};

}  // namespace latticeskin::cli
