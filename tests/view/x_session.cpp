#include "view/x_session.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace rs::test {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> environment_with(const std::map<std::string, std::optional<std::string>>& changes)
{
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
        std::string entry = *e;
        std::string name = entry.substr(0, entry.find('='));
        if (!changes.count(name))
            env.push_back(entry);
    }
    for (const auto& [name, value] : changes)
        if (value)
            env.push_back(name + "=" + *value);
    return env;
}

// fork + execve with stdout to `out_fd` (or /dev/null when -1) and stderr to `err_path` (or /dev/null).
pid_t spawn(const std::vector<std::string>& argv, const std::vector<std::string>& env, int out_fd,
            const std::filesystem::path& err_path, int keep_fd = -1)
{
    std::vector<std::string> args = argv, envs = env;
    std::vector<char*> a, e;
    for (std::string& s : args)
        a.push_back(s.data());
    a.push_back(nullptr);
    for (std::string& s : envs)
        e.push_back(s.data());
    e.push_back(nullptr);
    std::string err = err_path.empty() ? "/dev/null" : err_path.string();
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(out_fd >= 0 ? out_fd : null, 1);
        int err_fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(err_fd >= 0 ? err_fd : null, 2);
        for (int fd = 3; fd < 256; ++fd)
            if (fd != keep_fd)
                close(fd);
        // execvpe looks the program up on PATH.
        execvpe(a[0], a.data(), e.data());
        _exit(127);
    }
    if (pid < 0)
        throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    return pid;
}

} // namespace

bool on_path(const std::string& program)
{
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(dirs, dir, ':'))
        if (!dir.empty() && access((std::filesystem::path(dir) / program).c_str(), X_OK) == 0)
            return true;
    return false;
}

Child::Child(const std::vector<std::string>& argv, const std::map<std::string, std::optional<std::string>>& env,
             const std::filesystem::path& stderr_file)
    : stderr_file_(stderr_file)
{
    int fds[2];
    if (pipe(fds) != 0)
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    pid_ = spawn(argv, environment_with(env), fds[1], stderr_file);
    close(fds[1]);
    out_ = fds[0];
}

Child::~Child()
{
    if (pid_ > 0 && status_ == -1) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0)
        close(out_);
}

bool Child::read_some(std::chrono::milliseconds timeout)
{
    if (eof_)
        return false;
    pollfd p{out_, POLLIN, 0};
    int r = poll(&p, 1, int(timeout.count()));
    if (r <= 0)
        return false;
    char buffer[4096];
    ssize_t n = read(out_, buffer, sizeof(buffer));
    if (n <= 0) {
        eof_ = true;
        return false;
    }
    partial_.append(buffer, std::size_t(n));
    std::size_t newline;
    while ((newline = partial_.find('\n')) != std::string::npos) {
        lines_.push_back(partial_.substr(0, newline));
        partial_.erase(0, newline + 1);
    }
    return true;
}

std::optional<std::string> Child::wait_for(const std::function<bool(const std::string&)>& match,
                                           std::chrono::milliseconds timeout)
{
    Clock::time_point end = Clock::now() + timeout;
    for (;;) {
        while (consumed_ < lines_.size())
            if (match(lines_[consumed_++]))
                return lines_[consumed_ - 1];
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
        if (left.count() <= 0 || (!read_some(left) && eof_))
            return std::nullopt;
    }
}

int Child::wait(std::chrono::milliseconds timeout)
{
    Clock::time_point end = Clock::now() + timeout;
    while (Clock::now() < end) {
        int status = 0;
        pid_t r = waitpid(pid_, &status, WNOHANG);
        if (r == pid_) {
            status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            while (read_some(std::chrono::milliseconds(100))) {
            }
            return status_;
        }
        if (!read_some(std::chrono::milliseconds(50)) && eof_)
            usleep(20000);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    status_ = -2;
    return -1;
}

std::string Child::err() const
{
    std::ifstream in(stderr_file_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

Xvfb::Xvfb()
{
    int fds[2];
    if (pipe(fds) != 0)
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    // Xvfb writes the display number it found free to the -displayfd descriptor once it accepts clients.
    pid_ = spawn({"Xvfb", "-displayfd", std::to_string(fds[1]), "-screen", "0", "640x480x24", "-nolisten", "tcp"},
                 environment_with({}), -1, {}, fds[1]);
    close(fds[1]);
    std::string number;
    Clock::time_point end = Clock::now() + std::chrono::seconds(20);
    while (number.find('\n') == std::string::npos && Clock::now() < end) {
        pollfd p{fds[0], POLLIN, 0};
        if (poll(&p, 1, 200) <= 0)
            continue;
        char c[16];
        ssize_t n = read(fds[0], c, sizeof(c));
        if (n <= 0)
            break;
        number.append(c, std::size_t(n));
    }
    close(fds[0]);
    if (number.find('\n') == std::string::npos) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        throw std::runtime_error("Xvfb did not start");
    }
    number.resize(number.find('\n'));
    number.insert(number.begin(), ':');
    display_ = std::move(number);
}

Xvfb::~Xvfb()
{
    if (pid_ > 0) {
        kill(pid_, SIGTERM);
        int status = 0;
        for (int i = 0; i < 100 && waitpid(pid_, &status, WNOHANG) == 0; ++i)
            usleep(20000);
        if (waitpid(pid_, &status, WNOHANG) == 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
}

Ran run_on_display(const std::vector<std::string>& argv, const std::string& display)
{
    Child child(argv, {{"DISPLAY", display}}, {});
    Ran r;
    r.exit_code = child.wait(std::chrono::seconds(20));
    r.lines = child.lines();
    return r;
}

std::optional<std::string> frame_field(const std::string& line, const std::string& key)
{
    std::stringstream ss(line);
    std::string word;
    while (ss >> word)
        if (word.size() > key.size() && word.compare(0, key.size() + 1, key + "=") == 0)
            return word.substr(key.size() + 1);
    return std::nullopt;
}

std::optional<long> frame_number(const std::string& line, const std::string& key)
{
    std::optional<std::string> v = frame_field(line, key);
    if (!v)
        return std::nullopt;
    char* end = nullptr;
    long n = std::strtol(v->c_str(), &end, 10);
    return end && *end == '\0' ? std::optional<long>(n) : std::nullopt;
}

} // namespace rs::test
