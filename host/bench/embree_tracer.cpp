#include "bench/embree_tracer.h"

#include <stdexcept>

#ifdef RAYSTACK_HAVE_EMBREE

#include <atomic>
#include <chrono>
#include <limits>

#include <embree3/rtcore.h>

#include "bench/cpu_tracer.h"
#include "bench/measurement.h"

namespace rs::bench {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string error_name(RTCError e)
{
    switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
    }
}

} // namespace

struct EmbreeTracer::State {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::span<const glm::vec3> positions;
    bool robust = false;
    std::atomic<std::int64_t> bytes{0};
    std::string last_error;
    double build_cpu_seconds = 0.0;

    void check(const char* what)
    {
        const RTCError e = rtcGetDeviceError(device);
        if (e != RTC_ERROR_NONE)
            throw std::runtime_error(std::string("Embree: ") + what + ": " + error_name(e) +
                                     (last_error.empty() ? "" : " (" + last_error + ")"));
    }
};

bool embree_available() { return true; }

std::string embree_description()
{
    return "Embree " + std::to_string(RTC_VERSION_MAJOR) + "." + std::to_string(RTC_VERSION_MINOR) + "." +
           std::to_string(RTC_VERSION_PATCH) + ", isa=avx2";
}

EmbreeTracer::EmbreeTracer(std::span<const glm::vec3> positions, unsigned build_threads, bool robust)
    : state_(std::make_unique<State>())
{
    // avx2: the same 8-wide vectors lavapipe uses on this kind of CPU, the fair peer for one ray per lane.
    const std::string config = "isa=avx2,threads=" + std::to_string(build_threads);
    state_->device = rtcNewDevice(config.c_str());
    if (!state_->device)
        throw std::runtime_error("Embree: rtcNewDevice(\"" + config + "\"): " + error_name(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(
        state_->device, [](void* self, RTCError, const char* text) { static_cast<State*>(self)->last_error = text ? text : ""; },
        state_.get());
    rtcSetDeviceMemoryMonitorFunction(
        state_->device,
        [](void* self, ssize_t bytes, bool) {
            static_cast<State*>(self)->bytes += bytes;
            return true;
        },
        state_.get());
    state_->positions = positions;
    state_->robust = robust;
    try {
        rebuild();
    } catch (...) {
        if (state_->scene)
            rtcReleaseScene(state_->scene);
        rtcReleaseDevice(state_->device);
        throw;
    }
}

EmbreeTracer::~EmbreeTracer()
{
    if (state_->scene)
        rtcReleaseScene(state_->scene);
    rtcReleaseDevice(state_->device);
}

double EmbreeTracer::rebuild()
{
    State& s = *state_;
    if (s.scene) {
        rtcReleaseScene(s.scene);
        s.scene = nullptr;
    }
    const std::size_t triangles = s.positions.size() / 3;
    s.scene = rtcNewScene(s.device);
    rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_MEDIUM);
    if (s.robust)
        rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geometry = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    s.check("rtcNewGeometry");
    // Embree's own buffers are padded as its vector loads need; a triangle soup, like raystack's input.
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), 3 * triangles));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned), triangles));
    if (!vertices || !indices) {
        rtcReleaseGeometry(geometry);
        s.check("rtcSetNewGeometryBuffer");
        throw std::runtime_error("Embree: rtcSetNewGeometryBuffer failed");
    }
    for (std::size_t i = 0; i < 3 * triangles; ++i) {
        vertices[3 * i] = s.positions[i].x;
        vertices[3 * i + 1] = s.positions[i].y;
        vertices[3 * i + 2] = s.positions[i].z;
        indices[i] = unsigned(i);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(s.scene, geometry);
    rtcReleaseGeometry(geometry);
    s.check("geometry");
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    rtcCommitScene(s.scene);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    s.build_cpu_seconds = process_cpu_seconds() - cpu_start;
    s.check("rtcCommitScene");
    return seconds;
}

double EmbreeTracer::last_build_cpu_seconds() const { return state_->build_cpu_seconds; }

std::uint64_t EmbreeTracer::scene_bytes() const { return std::uint64_t(std::max<std::int64_t>(state_->bytes.load(), 0)); }

double EmbreeTracer::trace(std::span<const gpu::TraceRay> rays, bool any_hit, EmbreeApi api, unsigned threads,
                           std::vector<gpu::TraceHit>& hits) const
{
    hits.assign(rays.size(), gpu::TraceHit{kInf, gpu::RS_TRACE_MISS});
    RTCScene scene = state_->scene;
    auto single = [&](std::size_t begin, std::size_t end) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (std::size_t i = begin; i < end; ++i) {
            const gpu::TraceRay& r = rays[i];
            RTCRayHit rh;
            rh.ray = RTCRay{r.origin.x, r.origin.y, r.origin.z, r.t_min, r.direction.x, r.direction.y, r.direction.z,
                            0.0f, r.t_max, ~0u, 0u, 0u};
            if (any_hit) {
                rtcOccluded1(scene, &context, &rh.ray);
                if (rh.ray.tfar == -kInf)
                    hits[i] = {r.t_max, 0u};
            } else {
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(scene, &context, &rh);
                if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
                    hits[i] = {rh.ray.tfar, rh.hit.primID};
            }
        }
    };
    auto packets = [&](std::size_t begin, std::size_t end) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (std::size_t first = begin; first < end; first += 8) {
            alignas(32) int valid[8];
            alignas(32) RTCRayHit8 rh;
            for (int k = 0; k < 8; ++k) {
                const std::size_t i = first + k;
                valid[k] = i < end ? -1 : 0;
                const gpu::TraceRay& r = rays[i < end ? i : first];
                rh.ray.org_x[k] = r.origin.x;
                rh.ray.org_y[k] = r.origin.y;
                rh.ray.org_z[k] = r.origin.z;
                rh.ray.tnear[k] = r.t_min;
                rh.ray.dir_x[k] = r.direction.x;
                rh.ray.dir_y[k] = r.direction.y;
                rh.ray.dir_z[k] = r.direction.z;
                rh.ray.time[k] = 0.0f;
                rh.ray.tfar[k] = r.t_max;
                rh.ray.mask[k] = ~0u;
                rh.ray.id[k] = unsigned(k);
                rh.ray.flags[k] = 0u;
                rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
            }
            if (any_hit)
                rtcOccluded8(valid, scene, &context, &rh.ray);
            else
                rtcIntersect8(valid, scene, &context, &rh);
            for (int k = 0; k < 8 && first + k < end; ++k) {
                if (any_hit ? rh.ray.tfar[k] == -kInf : rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
                    hits[first + k] = any_hit ? gpu::TraceHit{rays[first + k].t_max, 0u}
                                              : gpu::TraceHit{rh.ray.tfar[k], rh.hit.primID[k]};
            }
        }
    };
    const auto start = std::chrono::steady_clock::now();
    if (api == EmbreeApi::single)
        parallel_chunks(rays.size(), threads, single);
    else
        parallel_chunks(rays.size(), threads, packets);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace rs::bench

#else // no Embree at build time

namespace rs::bench {

struct EmbreeTracer::State {};

bool embree_available() { return false; }
std::string embree_description() { return "Embree not found at build time (Debian: libembree-dev)"; }

EmbreeTracer::EmbreeTracer(std::span<const glm::vec3>, unsigned, bool) { throw std::runtime_error(embree_description()); }
EmbreeTracer::~EmbreeTracer() = default;
double EmbreeTracer::rebuild() { return 0.0; }
double EmbreeTracer::last_build_cpu_seconds() const { return 0.0; }
std::uint64_t EmbreeTracer::scene_bytes() const { return 0; }
double EmbreeTracer::trace(std::span<const gpu::TraceRay>, bool, EmbreeApi, unsigned, std::vector<gpu::TraceHit>&) const
{
    throw std::runtime_error(embree_description());
}

} // namespace rs::bench

#endif

namespace rs::bench {
const char* embree_api_name(EmbreeApi api) { return api == EmbreeApi::single ? "embree1" : "embree8"; }
} // namespace rs::bench
