#include "support/test_support.h"

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace rs::test {

std::filesystem::path source_dir() { return RAYSTACK_SOURCE_DIR; }

std::optional<std::filesystem::path> shared_dir()
{
    std::filesystem::path p = RAYSTACK_SHARED_DIR;
    if (std::filesystem::is_directory(p / "scenes"))
        return std::filesystem::canonical(p);
    return std::nullopt;
}

std::optional<std::filesystem::path> assimp_gltf_dir()
{
    std::filesystem::path p = "/usr/share/assimp/models/glTF2";
    if (std::filesystem::is_directory(p))
        return p;
    return std::nullopt;
}

// Everything one test process writes lives under one folder.
static std::filesystem::path process_dir()
{
    return std::filesystem::temp_directory_path() / ("raystack-test-" + std::to_string(getpid()));
}

std::filesystem::path scratch_dir()
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
    for (char& c : name)
        if (c == '/')
            c = '_';
    std::filesystem::path p = process_dir() / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
}

std::string base64(const std::vector<unsigned char>& data)
{
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < data.size(); i += 3) {
        std::uint32_t v = std::uint32_t(data[i]) << 16;
        if (i + 1 < data.size())
            v |= std::uint32_t(data[i + 1]) << 8;
        if (i + 2 < data.size())
            v |= data[i + 2];
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[v & 63] : '=';
    }
    return out;
}

static std::string slurp(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

CommandResult run_raystack(const std::vector<std::string>& args, std::chrono::seconds limit)
{
    std::filesystem::path dir = process_dir() / "commands";
    std::filesystem::create_directories(dir);
    static int counter = 0;
    std::filesystem::path out = dir / ("out" + std::to_string(counter) + ".txt");
    std::filesystem::path err = dir / ("err" + std::to_string(counter) + ".txt");
    ++counter;
    CommandResult result;
    pid_t pid = fork();
    if (pid == 0) {
        std::FILE* o = std::freopen(out.c_str(), "w", stdout);
        std::FILE* e = std::freopen(err.c_str(), "w", stderr);
        (void)o;
        (void)e;
        std::vector<char*> argv;
        std::string binary = RAYSTACK_BINARY;
        argv.push_back(binary.data());
        std::vector<std::string> copy = args;
        for (std::string& a : copy)
            argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(binary.c_str(), argv.data());
        _exit(127);
    }
    int status = 0;
    if (limit.count() > 0) {
        const auto deadline = std::chrono::steady_clock::now() + limit;
        while (waitpid(pid, &status, WNOHANG) == 0) {
            if (std::chrono::steady_clock::now() >= deadline) {
                kill(pid, SIGKILL);
                waitpid(pid, &status, 0);
                result.timed_out = true;
                break;
            }
            usleep(20000);
        }
    } else {
        waitpid(pid, &status, 0);
    }
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    result.out = slurp(out);
    result.err = slurp(err);
    return result;
}

} // namespace rs::test
