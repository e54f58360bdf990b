#include "support/cli_expectations.h"

#include <gtest/gtest.h>

namespace rs::test {

int line_count(const std::string& s)
{
    int n = 0;
    for (char c : s)
        n += c == '\n';
    return n;
}

std::string project_cornell_box() { return (source_dir() / "scenes" / "cornell-box.gltf").string(); }

void expect_one_error_line(const CommandResult& r, int exit_code, const std::string& expected)
{
    EXPECT_EQ(r.exit_code, exit_code) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
}

void expect_clean_failure(const CommandResult& r, int exit_code, const std::string& expected,
                          const std::filesystem::path& output)
{
    expect_one_error_line(r, exit_code, expected);
    EXPECT_FALSE(std::filesystem::exists(output));
    for (const auto& entry : std::filesystem::directory_iterator(output.parent_path()))
        EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << entry.path();
}

} // namespace rs::test
