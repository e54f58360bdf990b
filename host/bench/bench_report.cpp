#include "bench/bench_report.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace rs::bench {

void Report::add(nlohmann::json fields, const Measurement& value)
{
    fields["median"] = value.median;
    fields["min"] = value.min;
    fields["max"] = value.max;
    fields["repeats"] = value.repeats;
    fields["spread_too_wide"] = value.spread_too_wide();
    if (!fields.contains("status"))
        fields["status"] = "ok";
    wide_spreads_ += value.spread_too_wide();
    records_.push_back(std::move(fields));
}

void Report::add(nlohmann::json fields)
{
    if (!fields.contains("status"))
        fields["status"] = "ok";
    records_.push_back(std::move(fields));
}

void Report::write_json(const std::filesystem::path& path) const
{
    const nlohmann::json document{{"context", context_}, {"records", records_}};
    const std::filesystem::path temporary = path.string() + ".tmp-" + std::to_string(getpid());
    {
        std::ofstream out(temporary, std::ios::trunc);
        if (!out)
            throw std::runtime_error(path.string() + ": cannot be opened for writing");
        out << document.dump(1) << "\n";
        if (!out.flush()) {
            std::error_code ignored;
            std::filesystem::remove(temporary, ignored);
            throw std::runtime_error(path.string() + ": write failed");
        }
    }
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) {
        std::filesystem::remove(temporary, error);
        throw std::runtime_error(path.string() + ": cannot be renamed into place");
    }
}

std::string fixed(double v, int precision)
{
    char text[48];
    std::snprintf(text, sizeof(text), "%.*f", precision, v);
    return text;
}

std::string pad(std::string s, std::size_t width)
{
    if (s.size() < width)
        s.append(width - s.size(), ' ');
    return s;
}

std::string format_measurement(const Measurement& m, int precision)
{
    if (m.repeats == 0)
        return "-";
    char text[96];
    std::snprintf(text, sizeof(text), "%.*f [%.*f..%.*f]%s", precision, m.median, precision, m.min, precision, m.max,
                  m.spread_too_wide() ? " !" : "");
    return text;
}

} // namespace rs::bench
