#version 460
#extension GL_GOOGLE_include_directive : require
// Ray reordering, pass 2 of 3 (shared/ray_order.h): replaces each cell's count by the number of rays in the
// cells before it (an exclusive prefix sum), its first slot. One workgroup: invocation i owns the i-th
// run of counts.z / 256 cells, sums it, the workgroup scans the 256 sums in shared memory (Hillis and
// Steele's doubling scan, "Data parallel algorithms", CACM 1986), and each invocation writes its run's
// prefixes from its run's offset. The cells are about as many as the rays (RayOrder::bits_for), so this
// pass, on one workgroup, reads each cell twice and writes it once while the other two touch each ray once.

#include "lib/ray_order_bindings.glsl"

layout(local_size_x = RS_ORDER_SCAN_WORKGROUP_SIZE) in;

shared uint run_sums[RS_ORDER_SCAN_WORKGROUP_SIZE];

void main()
{
    uint run = order.counts.z / RS_ORDER_SCAN_WORKGROUP_SIZE;
    uint first = gl_LocalInvocationID.x * run;
    uint sum = 0u;
    for (uint c = first; c < first + run; ++c)
        sum += order_cells[c];
    run_sums[gl_LocalInvocationID.x] = sum;
    barrier();
    for (uint stride = 1u; stride < RS_ORDER_SCAN_WORKGROUP_SIZE; stride *= 2u) {
        uint before = gl_LocalInvocationID.x >= stride ? run_sums[gl_LocalInvocationID.x - stride] : 0u;
        barrier();
        run_sums[gl_LocalInvocationID.x] += before;
        barrier();
    }
    // run_sums now holds inclusive sums: this run starts after all runs before it.
    uint slot = run_sums[gl_LocalInvocationID.x] - sum;
    for (uint c = first; c < first + run; ++c) {
        uint count = order_cells[c];
        order_cells[c] = slot;
        slot += count;
    }
}
