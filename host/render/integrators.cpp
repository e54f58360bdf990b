#include "render/integrators.h"

#include <algorithm>

namespace rs {

const std::vector<IntegratorInfo>& integrators()
{
    static const std::vector<IntegratorInfo> list = {
        {"raycast", "ray casting (Appel 1968): nearest hit, Phong shading, one shadow ray per light"},
        {"whitted", "Whitted ray tracing (1980): the ray tree of mirror reflection and refraction, Fresnel, soft "
                    "shadows from area lights, glossy reflection"},
        {"path", "Monte Carlo path tracing: glTF PBR materials, next-event estimation with MIS, environment "
                 "lighting, progressive"},
    };
    return list;
}

bool is_integrator(const std::string& name)
{
    const auto& list = integrators();
    return std::any_of(list.begin(), list.end(), [&](const IntegratorInfo& i) { return i.name == name; });
}

} // namespace rs
