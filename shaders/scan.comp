#version 460
// Pass 3, the prefix-sum half of binning: one workgroup turns the per-tile counts into
// exclusive offsets, so every tile's list is sized exactly. Each thread sums a contiguous
// chunk, the chunk sums are scanned in shared memory, then each chunk is written out.
#include "common.glsl"

layout(local_size_x = SCAN_WG) in;

shared uint partial[SCAN_WG];

void main() {
    uint lane = gl_LocalInvocationID.x;
    uint n = view.tile_total;
    uint chunk = (n + SCAN_WG - 1u) / SCAN_WG;
    uint begin = min(lane * chunk, n);
    uint end = min(begin + chunk, n);

    uint sum = 0u;
    for (uint i = begin; i < end; i++) {
        sum += list_len[i];
    }
    partial[lane] = sum;
    barrier();

    // Hillis-Steele inclusive scan of the chunk sums.
    for (uint step = 1u; step < SCAN_WG; step <<= 1u) {
        uint add = lane >= step ? partial[lane - step] : 0u;
        barrier();
        partial[lane] += add;
        barrier();
    }

    uint running = partial[lane] - sum;   // exclusive prefix of this chunk
    for (uint i = begin; i < end; i++) {
        list_start[i] = running;
        list_cursor[i] = running;
        running += list_len[i];
    }
}
