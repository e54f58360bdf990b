// The benchmark's output: one JSON record per measurement (written with --json) and the readable table.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/measurement.h"

namespace rs::bench {

class Report {
public:
    // Run-wide facts: device, driver, CPU, threads, Embree, date, command.
    void set_context(const std::string& key, const std::string& value) { context_[key] = value; }
    // A measurement: `fields` says what (scene, kind, tracer, rays, threads, unit); value gives the figures.
    void add(nlohmann::json fields, const Measurement& value);
    // A fact that is not a repeated measurement (node count, agreement, a skipped measurement and why).
    void add(nlohmann::json fields);
    const nlohmann::json& records() const { return records_; }
    // {"context": {...}, "records": [...]}, through a temporary file renamed into place. Throws
    // std::runtime_error naming the file.
    void write_json(const std::filesystem::path& path) const;
    std::size_t wide_spreads() const { return wide_spreads_; }

private:
    nlohmann::json context_ = nlohmann::json::object();
    nlohmann::json records_ = nlohmann::json::array();
    std::size_t wide_spreads_ = 0;
};

// "12.3 [11.9..12.8]", with " !" appended when the spread is too wide to trust.
std::string format_measurement(const Measurement& m, int precision = 2);
// v with `precision` digits after the point ("%.*f").
std::string fixed(double v, int precision);
// s, padded with spaces to at least `width` characters (the tables' columns).
std::string pad(std::string s, std::size_t width);

} // namespace rs::bench
