// What a scene gets when its file leaves something out that every render needs: a camera and a light.
//
// Camera (when the scene has none): a 45-degree vertical field of view looking at the centre of the world
// bounds from the +Z side (glTF's "front", section 3.4), 15 degrees above the horizontal, at the distance
// where the bounding sphere of the bounds fits the vertical field of view with a 5% margin. Every point of
// the bounds is then in view for any aspect ratio of at least 1 (a narrower image crops the sides). The
// camera's aspect is left unset, so the image size decides it.
//
// Light: integrators that light surfaces only by punctual lights (raycast, whitted) need one; integrators
// that also sample emissive surfaces and the environment (path) need one only when nothing emits. When it is needed and the
// scene has no punctual light, one point light is added, reported once on `notes`.
//  * If some triangles emit, the light stands in for them: it sits at their centroid weighted by emitted
//    power (area x mean emitted radiance), moved off the emitting surface by 1% of the scene's bounding
//    diagonal along their power-weighted mean front-face normal (so that it is not inside the emitter's
//    plane, where a ray caster would find it shadowed by the emitter itself), and its intensity in W/sr
//    per channel is the sum of emitted radiance x area: the on-axis radiant intensity of a flat Lambertian
//    emitter (I = L A), so surfaces straight in front of the emitters receive about the direct light the
//    emitters would give them. This fits what scenes usually have, a few emitters facing one way
//    (ceiling lights). Emitters that face every way (an emitting enclosure: the power-weighted mean normal
//    is shorter than half the mean) have no such stand-in; the headlight below is used instead.
//  * Otherwise it is a headlight at the camera with intensity d^2 per channel, d the distance from the
//    camera to the centre of the bounds, so that the irradiance there is 1 W/m^2: a white diffuse surface
//    facing the camera at the centre then has radiance 1/pi, well inside a display's range.
#pragma once

#include <ostream>

#include "scene/scene.h"

namespace rs {

enum class LightSources {
    punctual_only,      // emissive surfaces are drawn but light nothing
    punctual_and_emitters,
};

void complete_scene(Scene& scene, std::ostream& notes, LightSources sources = LightSources::punctual_only);

// The camera complete_scene adds to a scene without one.
Camera default_camera(const Bounds& bounds);

} // namespace rs
