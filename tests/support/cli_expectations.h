// What the CLI tests expect of a failed raystack run: one error line, a non-zero exit, no output file.
#pragma once

#include <filesystem>
#include <string>

#include "support/test_support.h"

namespace rs::test {

int line_count(const std::string& s);
std::string project_cornell_box(); // scenes/cornell-box.gltf

// A non-zero exit `exit_code` and one line on stderr that says error and contains `expected`.
void expect_one_error_line(const CommandResult& r, int exit_code, const std::string& expected);
// The same, and neither `output` nor a temporary file beside it exists.
void expect_clean_failure(const CommandResult& r, int exit_code, const std::string& expected,
                          const std::filesystem::path& output);

} // namespace rs::test
