// Punctual lights as KHR_lights_punctual defines them: the irradiance a light delivers to a point, on a
// surface facing the light.
#ifndef RAYSTACK_LIB_LIGHTS_GLSL
#define RAYSTACK_LIB_LIGHTS_GLSL

#include "lib/bindings.glsl"

struct LightSample {
    vec3 direction;   // unit, from the point towards the light
    float distance;   // to the light; infinite for directional lights
    vec3 irradiance;  // W m^-2 on a surface perpendicular to `direction`
};

LightSample sample_light(Light light, vec3 p)
{
    LightSample s;
    if (light.kind.x == RS_LIGHT_DIRECTIONAL) {
        s.direction = -light.direction.xyz;
        s.distance = 1.0 / 0.0;
        s.irradiance = light.intensity.rgb;
        return s;
    }
    vec3 to_light = light.position.xyz - p;
    float d2 = max(dot(to_light, to_light), 1e-12);
    s.distance = sqrt(d2);
    s.direction = to_light / s.distance;
    // Inverse square law; with a range, the spec's recommended window brings it smoothly to zero there.
    float attenuation = 1.0 / d2;
    float range = light.position.w;
    if (range > 0.0) {
        float r = s.distance / range;
        attenuation *= clamp(1.0 - r * r * r * r, 0.0, 1.0);
    }
    if (light.kind.x == RS_LIGHT_SPOT) {
        float cd = dot(light.direction.xyz, -s.direction);
        float a = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
        attenuation *= a * a;
    }
    s.irradiance = light.intensity.rgb * attenuation;
    return s;
}

#endif
