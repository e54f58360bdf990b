// The integrators raystack offers; each is one compute shader shaders/<name>.comp.
#pragma once

#include <string>
#include <vector>

namespace rs {

struct IntegratorInfo {
    std::string name;
    std::string summary;
};

const std::vector<IntegratorInfo>& integrators();
bool is_integrator(const std::string& name);

} // namespace rs
