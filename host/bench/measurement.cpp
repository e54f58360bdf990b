#include "bench/measurement.h"

#include <algorithm>
#include <chrono>
#include <ctime>

namespace rs::bench {

Measurement summarise(std::vector<double> values)
{
    Measurement m;
    if (values.empty())
        return m;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    m.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    m.min = values.front();
    m.max = values.back();
    m.repeats = int(n);
    return m;
}

Measurement measure_rate(int repeats, double work, const std::function<double()>& run)
{
    std::vector<double> rates;
    for (int i = 0; i < repeats; ++i) {
        const double seconds = run();
        if (seconds > 0.0)
            rates.push_back(work / seconds);
    }
    return summarise(rates);
}

PairedRates measure_alternated(int pairs, double work_a, const std::function<double()>& run_a, double work_b,
                               const std::function<double()>& run_b)
{
    run_a();
    run_b();
    std::vector<double> a, b, ratio;
    for (int p = 0; p < pairs; ++p) {
        a.push_back(work_a / std::max(run_a(), 1e-12));
        b.push_back(work_b / std::max(run_b(), 1e-12));
        ratio.push_back(a.back() / b.back());
    }
    return {summarise(a), summarise(b), summarise(ratio)};
}

bool another_pair(int done, int repeats, double spent_seconds, double budget_seconds)
{
    const int most = (3 * repeats) | 1;
    return done < most && (done < repeats || spent_seconds < budget_seconds || done % 2 == 0);
}

double wall_seconds(const std::function<void()>& body)
{
    const auto start = std::chrono::steady_clock::now();
    body();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double process_cpu_seconds()
{
    // std::clock is the process' CPU time (C11 7.27.2.1; glibc: CLOCK_PROCESS_CPUTIME_ID, every thread).
    return double(std::clock()) / double(CLOCKS_PER_SEC);
}

} // namespace rs::bench
