#include "packed/primitives.h"

#include <glm/gtc/constants.hpp>

namespace rs {

gpu::Triangle to_gpu_primitive(const Shape& s)
{
    gpu::Triangle t{};
    t.v0 = s.center;
    t.material = s.material;
    switch (s.kind) {
    case Shape::Kind::sphere:
        t.v1 = glm::vec3(s.radius, 0.0f, 0.0f);
        t.flags = gpu::RS_PRIMITIVE_SPHERE;
        break;
    case Shape::Kind::plane:
        t.v1 = s.u;
        t.v2 = s.v;
        t.flags = gpu::RS_PRIMITIVE_PLANE;
        break;
    case Shape::Kind::disk:
        t.v1 = s.u;
        t.v2 = s.v;
        t.flags = gpu::RS_PRIMITIVE_DISK;
        break;
    }
    return t;
}

float primitive_area(const gpu::Triangle& t)
{
    switch (t.flags & gpu::RS_PRIMITIVE_KIND_MASK) {
    case gpu::RS_PRIMITIVE_SPHERE: return 4.0f * glm::pi<float>() * t.v1.x * t.v1.x;
    case gpu::RS_PRIMITIVE_PLANE: return 4.0f * glm::length(glm::cross(t.v1, t.v2));
    case gpu::RS_PRIMITIVE_DISK: return glm::pi<float>() * glm::length(glm::cross(t.v1, t.v2));
    default: return 0.5f * glm::length(glm::cross(t.v1 - t.v0, t.v2 - t.v0));
    }
}

} // namespace rs
