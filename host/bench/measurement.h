// Repeated measurements summarised as the median with the range, and the judgement whether the range is
// too wide for the median to be trusted (another process took the cores, a clock changed).
#pragma once

#include <functional>
#include <vector>

namespace rs::bench {

struct Measurement {
    double median = 0.0;
    double min = 0.0;
    double max = 0.0;
    int repeats = 0;
    // (max - min) / median above this: the bench says so next to the figure.
    static constexpr double spread_limit = 0.25;
    bool spread_too_wide() const { return repeats > 1 && median > 0.0 && (max - min) / median > spread_limit; }
};

Measurement summarise(std::vector<double> values);

// A rate (work / seconds) from each of `repeats` runs of `run`, which returns the seconds it took.
Measurement measure_rate(int repeats, double work, const std::function<double()>& run);

// Two things timed alternately, one of each per pair after one warm-up run of each, so that the machine's
// speed changing during the measurement falls on both alike: their rates (work / seconds of each run) and
// the median over the pairs of rate a / rate b, not a ratio of medians.
struct PairedRates {
    Measurement a, b, ratio;
};
PairedRates measure_alternated(int pairs, double work_a, const std::function<double()>& run_a, double work_b,
                               const std::function<double()>& run_b);

// Whether a paired measurement (two things timed alternately, one of each per pair) runs another pair after
// `done`: at least `repeats` pairs; then more while they have taken under `budget_seconds`, up to three times
// `repeats`; and always an odd number in the end, so that a median is one pair's.
bool another_pair(int done, int repeats, double spent_seconds, double budget_seconds);

// Seconds of wall-clock time that `body` takes.
double wall_seconds(const std::function<void()>& body);

// CPU time this process has used so far (every thread, user and system), seconds.
double process_cpu_seconds();

} // namespace rs::bench
