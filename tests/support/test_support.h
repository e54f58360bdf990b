// Helpers shared by the test binaries: where the data lives, scratch folders, running the raystack binary.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rs::test {

std::filesystem::path source_dir();
// ../shared beside the checkout, or nullopt when it is absent (tests then GTEST_SKIP).
std::optional<std::filesystem::path> shared_dir();
// Debian's assimp-testmodels glTF 2.0 folder, or nullopt when it is absent.
std::optional<std::filesystem::path> assimp_gltf_dir();
// A fresh, empty folder for the current test.
std::filesystem::path scratch_dir();

// Standard base64 (RFC 4648), for the data URIs of glTF files the tests write.
std::string base64(const std::vector<unsigned char>& data);

struct CommandResult {
    int exit_code = -1;
    std::string out;
    std::string err;
    bool timed_out = false; // killed (SIGKILL, exit_code 137) after the run's time limit
};
// Runs the built raystack binary with the given arguments (no shell), capturing stdout and stderr. With a
// time limit (> 0), a run still going after it is killed, so that a hang fails the test that met it.
CommandResult run_raystack(const std::vector<std::string>& args, std::chrono::seconds limit = std::chrono::seconds(0));

} // namespace rs::test
