// What the viewer's window tests need around the raystack binary: an Xvfb server on a free display, child
// processes whose stdout is read line by line as they run, and xdotool for input.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace rs::test {

bool on_path(const std::string& program);

// A child process started with the environment of this one, changed by `env` (a value sets the
// variable, nullopt removes it); stdout comes through a pipe, stderr goes to a file.
class Child {
public:
    Child(const std::vector<std::string>& argv, const std::map<std::string, std::optional<std::string>>& env,
          const std::filesystem::path& stderr_file);
    ~Child(); // kills the process if it still runs
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    // Reads stdout until a line satisfies `match` (returned), the stream ends or `timeout` passes (nullopt).
    std::optional<std::string> wait_for(const std::function<bool(const std::string&)>& match, std::chrono::milliseconds timeout);
    // The exit code, or -1 when it has not exited within `timeout` (it is then killed). Reads the rest of
    // stdout meanwhile.
    int wait(std::chrono::milliseconds timeout);
    const std::vector<std::string>& lines() const { return lines_; }
    std::string err() const;

private:
    bool read_some(std::chrono::milliseconds timeout); // false at the end of the stream or on timeout
    pid_t pid_ = -1;
    int out_ = -1;
    bool eof_ = false;
    std::string partial_;
    std::vector<std::string> lines_;
    std::size_t consumed_ = 0; // lines wait_for has looked at
    std::filesystem::path stderr_file_;
    int status_ = -1;
};

// An Xvfb server on a display number it chooses itself (-displayfd), stopped with the object.
class Xvfb {
public:
    static bool installed() { return on_path("Xvfb"); }
    Xvfb(); // throws std::runtime_error when the server does not come up
    ~Xvfb();
    Xvfb(const Xvfb&) = delete;
    Xvfb& operator=(const Xvfb&) = delete;
    const std::string& display() const { return display_; }

private:
    pid_t pid_ = -1;
    std::string display_;
};

// Runs a command on `display` to completion (xdotool); returns its exit code and stdout.
struct Ran {
    int exit_code = -1;
    std::vector<std::string> lines;
};
Ran run_on_display(const std::vector<std::string>& argv, const std::string& display);

// The value of `key=value` in a frame line of `raystack view --log-frames`, or nullopt.
std::optional<std::string> frame_field(const std::string& line, const std::string& key);
std::optional<long> frame_number(const std::string& line, const std::string& key);

} // namespace rs::test
