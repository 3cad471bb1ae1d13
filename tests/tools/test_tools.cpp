// The command-line conventions of every program (tools/ and samples/), run as a user runs them:
// --help prints the usage on stdout and exits 0; a bad command line exits 2 with the usage on
// stderr; a failure exits 1 with one message; the turntable's progress is a bar only on a
// terminal, and it cleans up after itself without touching a folder it did not write.
#include <doctest/doctest.h>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "builtin_bake.h"

namespace {

namespace fs = std::filesystem;

struct Program {
    const char* name;
    const char* path;
};

const std::vector<Program>& programs() {
    static const std::vector<Program> all = {
        {"latticeskin-inspect", LATTICESKIN_INSPECT},
        {"latticeskin-bake", LATTICESKIN_BAKE},
        {"latticeskin-bench", LATTICESKIN_BENCH},
#ifdef LATTICESKIN_TURNTABLE
        {"latticeskin-turntable", LATTICESKIN_TURNTABLE},
        {"latticeskin-viewer", LATTICESKIN_VIEWER},
#endif
    };
    return all;
}

// A folder of its own under the temporary directory, removed at the end.
struct Folder {
    fs::path path;
    explicit Folder(const std::string& name)
        : path(fs::temp_directory_path() /
               ("latticeskin-tools-" + std::to_string(getpid()) + "-" + name)) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~Folder() { fs::remove_all(path); }
};

std::string read(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

// 'path', for the shell (appended piecewise: GCC 12 misreads "'" + std::string as -Wrestrict).
std::string shell_quoted(const fs::path& path) {
    std::string out = "'";
    out += path.string();
    out += "'";
    return out;
}

struct Run {
    int status = -1;
    std::string out, err;
};

// Runs `path arguments` through the shell with stdout and stderr in files (not a terminal).
Run run(const std::string& path, const std::string& arguments) {
    const Folder logs("logs");
    const std::string command = shell_quoted(path) + " " + arguments + " > " +
                                shell_quoted(logs.path / "out") + " 2> " +
                                shell_quoted(logs.path / "err");
    const int status = std::system(command.c_str());
    Run run;
    run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = read(logs.path / "out");
    run.err = read(logs.path / "err");
    return run;
}

#ifdef LATTICESKIN_TURNTABLE
// Runs the program on a pseudo-terminal (stdout and stderr both); returns what it wrote there.
std::string run_on_terminal(const std::string& path, const std::vector<std::string>& arguments,
                            int& status) {
    int master = -1;
    const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
    REQUIRE(pid >= 0);
    if (pid == 0) {
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(path.c_str()));
        for (const std::string& a : arguments)
            argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(path.c_str(), argv.data());
        _exit(127);
    }
    std::string text;
    char buffer[4096];
    for (ssize_t n; (n = ::read(master, buffer, sizeof buffer)) > 0;)
        text.append(buffer, std::size_t(n));
    close(master);
    int raw = 0;
    waitpid(pid, &raw, 0);
    status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return text;
}
#endif

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        out.push_back(text.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

const char* const exit_status_line =
    "Exit status: 0 on success, 1 on failure (a message on stderr), 2 for a bad command line.";

// A PNG signature: a file of another kind.
void write_png_header(const fs::path& path) {
    std::ofstream(path, std::ios::binary) << "\x89PNG\r\n\x1a\n";
}

const std::string not_gltf =
    "picture.png: not a glTF or GLB file (it starts with neither the GLB magic \"glTF\" nor JSON)";

}  // namespace

TEST_CASE("every program prints its usage for --help and -h on stdout and exits 0") {
    for (const Program& program : programs()) {
        for (const char* flag : {"--help", "-h"}) {
            INFO(program.name << " " << flag);
            const Run help = run(program.path, flag);
            CHECK(help.status == 0);
            CHECK(help.out.starts_with(std::string("usage: ") + program.name));
            CHECK(help.out.find(exit_status_line) != std::string::npos);
            CHECK(help.err.empty());
        }
    }
}

TEST_CASE("every program refuses an unknown option with status 2, naming it, with its usage") {
    for (const Program& program : programs()) {
        INFO(program.name);
        const Run refused = run(program.path, "--no-such-option");
        CHECK(refused.status == 2);
        CHECK(refused.err.starts_with(std::string(program.name) + ": "));
        CHECK(refused.err.find("--no-such-option") != std::string::npos);
        CHECK(refused.err.find(std::string("usage: ") + program.name) != std::string::npos);
        CHECK(refused.err.find(exit_status_line) != std::string::npos);
        CHECK(refused.out.empty());
    }
}

TEST_CASE("bad values are usage errors (status 2): inspect --mode, bench --suite") {
    const Folder folder("values");
    const std::string model = shell_quoted(folder.path / "model.gltf");
    const Run mode = run(LATTICESKIN_INSPECT, model + " --mode foo");
    CHECK(mode.status == 2);
    CHECK(lines(mode.err).front() ==
          "latticeskin-inspect: --mode foo is not supported (supported: lbs|lattice)");
    const Run suite = run(LATTICESKIN_BENCH, "--suite nosuch");
    CHECK(suite.status == 2);
    CHECK(lines(suite.err).front() == "latticeskin-bench: unknown suite 'nosuch' (see --list)");
    const Run no_output = run(LATTICESKIN_BAKE, model);
    CHECK(no_output.status == 2);
    CHECK(lines(no_output.err).front() == "latticeskin-bake: no output file given (-o FILE)");
    const Run builtin = run(LATTICESKIN_BAKE, "--builtin walker -o " + model);
    CHECK(builtin.status == 2);
    CHECK(lines(builtin.err).front() ==
          "latticeskin-bake: --builtin: 'walker' is not default or tube");
    const Run both = run(LATTICESKIN_BAKE, model + " --builtin tube -o " + model);
    CHECK(both.status == 2);
    CHECK(lines(both.err).front() == "latticeskin-bake: give one MODEL or --builtin");
    CHECK_FALSE(fs::exists(folder.path / "model.gltf"));
}

TEST_CASE("a file that is neither glTF nor GLB fails with status 1 and says so") {
    const Folder folder("not-gltf");
    write_png_header(folder.path / "picture.png");
    const std::string picture = shell_quoted(folder.path / "picture.png");
    const Run inspect = run(LATTICESKIN_INSPECT, picture);
    CHECK(inspect.status == 1);
    CHECK(inspect.err == "latticeskin-inspect: " + not_gltf + "\n");
    const Run bake =
        run(LATTICESKIN_BAKE, picture + " -o " + shell_quoted(folder.path / "picture.bake"));
    CHECK(bake.status == 1);
    CHECK(bake.err == "latticeskin-bake: " + not_gltf + "\n");
    CHECK_FALSE(fs::exists(folder.path / "picture.bake"));
#ifdef LATTICESKIN_TURNTABLE
    const Run turntable =
        run(LATTICESKIN_TURNTABLE, picture + " --backend osmesa --size 32x32 --frames 1 --out " +
                                       shell_quoted(folder.path / "frames"));
    CHECK(turntable.status == 1);
    CHECK(turntable.err.find(not_gltf) != std::string::npos);
#endif
}

#ifdef LATTICESKIN_TURNTABLE
TEST_CASE("the turntable's progress is a plain line per tenth of its frames in a log") {
    const Folder folder("progress-log");
    const Run turntable =
        run(LATTICESKIN_TURNTABLE, shell_quoted(latticeskin::test::builtin_bake("default")) +
                                       " --backend osmesa --size 16x16 --frames 20 --out " +
                                       shell_quoted(folder.path / "frames"));
    REQUIRE(turntable.status == 0);
    CHECK(turntable.err.find('\r') == std::string::npos);
    std::vector<std::string> progress;
    for (const std::string& line : lines(turntable.err)) {
        if (line.starts_with("latticeskin-turntable: frames: ")) progress.push_back(line);
    }
    REQUIRE(progress.size() == 10);
    for (int tenth = 1; tenth <= 10; ++tenth) {
        CHECK(progress[std::size_t(tenth - 1)] ==
              "latticeskin-turntable: frames: " + std::to_string(10 * tenth) + "% (" +
                  std::to_string(2 * tenth) + "/20)");
    }
}

TEST_CASE("the turntable's progress is a bar redrawn in place on a terminal") {
    const Folder folder("progress-terminal");
    int status = -1;
    const std::string text = run_on_terminal(
        LATTICESKIN_TURNTABLE,
        {latticeskin::test::builtin_bake("default"), "--backend", "osmesa", "--size", "16x16",
         "--frames", "3", "--out", (folder.path / "frames").string()},
        status);
    INFO(text);
    CHECK(status == 0);
    CHECK(text.find("\rlatticeskin-turntable: frames [##########....................] 1/3") !=
          std::string::npos);
    CHECK(text.find("\rlatticeskin-turntable: frames [##############################] 3/3") !=
          std::string::npos);
    CHECK(text.find("frames: 100% (3/3)") == std::string::npos);  // no log lines
}

TEST_CASE("latticeskin-bake --builtin default renders frame for frame as the default asset") {
    const Folder folder("builtin");
    const std::string frames = " --backend osmesa --size 32x32 --frames 3 --out ";
    REQUIRE(run(LATTICESKIN_TURNTABLE, frames + shell_quoted(folder.path / "asset")).status == 0);
    const Run baked =
        run(LATTICESKIN_TURNTABLE, shell_quoted(latticeskin::test::builtin_bake("default")) +
                                       frames + shell_quoted(folder.path / "bake") + " --compare " +
                                       shell_quoted(folder.path / "asset"));
    INFO(baked.err);
    CHECK(baked.status == 0);
    CHECK(baked.out.find("compare: 0 of 3 frames differ") != std::string::npos);
}

TEST_CASE("the turntable removes its own earlier frames and refuses a folder it did not write") {
    const Folder folder("stale");
    const fs::path frames = folder.path / "frames";
    const std::string common = " --backend osmesa --size 16x16 --out " + shell_quoted(frames);
    const std::string model = shell_quoted(latticeskin::test::builtin_bake("default")) + " ";
    const Run first = run(LATTICESKIN_TURNTABLE, model + "--frames 4" + common);
    REQUIRE(first.status == 0);
    CHECK(first.out.find("output: removed") == std::string::npos);  // the folder was new
    CHECK(fs::exists(frames / "frame-0003.png"));
    fs::copy_file(frames / "frame-0000.png", frames / "notes.png");  // not the turntable's name

    const Run second = run(LATTICESKIN_TURNTABLE, model + "--frames 2" + common);
    REQUIRE(second.status == 0);
    CHECK(second.out.find("output: removed 6 files of an earlier run (frame-NNNN.png, "
                          "contact-sheet.png, report.json, animation.webp) from " +
                          frames.string()) != std::string::npos);
    CHECK(fs::exists(frames / "frame-0000.png"));
    CHECK(fs::exists(frames / "frame-0001.png"));
    CHECK_FALSE(fs::exists(frames / "frame-0002.png"));
    CHECK_FALSE(fs::exists(frames / "frame-0003.png"));
    CHECK(fs::exists(frames / "contact-sheet.png"));
    CHECK(fs::exists(frames / "notes.png"));  // only its own files go

    const fs::path foreign = folder.path / "foreign";
    fs::create_directories(foreign);
    std::ofstream(foreign / "frame-0000.png") << "someone else's";
    const Run refused =
        run(LATTICESKIN_TURNTABLE,
            model + "--frames 1 --backend osmesa --size 16x16 --out " + shell_quoted(foreign));
    CHECK(refused.status == 1);
    CHECK(refused.err == "latticeskin-turntable: " + foreign.string() +
                             ": the output folder is not empty and was not written by "
                             "latticeskin-turntable (it has no .latticeskin-turntable): choose "
                             "another --out or empty it\n");
    CHECK(read(foreign / "frame-0000.png") == "someone else's");
}
#endif
