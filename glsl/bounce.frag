#version 450
// Bounce pass (report 2.1 step 7): indirect radiance by equation 3,
//   L_ind(P) = sum_i rho/pi * L_pixel * (1 - V(w_i)) * A_s cos(theta_s) cos(theta_r) / d_i^2,
// where the sender S_i is the surface at the pixel that sample i's point projects to, and
// L_pixel is the sender's L_dir (raw or blurred). Only samples the DO pass marked as
// occluded are visited (its occluder mask), so the occluder test is not repeated: a
// sample's pixel is recomputed from the sample array and the step DO recorded
// (arithmetic only), and only senders are fetched. Samples past the record (64 with one
// point per direction, 16 with several) are tested here. An occluder only the wide
// view sees (wide_view) sends nothing in either case: its L_dir is unknown.
//
// Occluders no view of the eye contains: where the sky cameras (SKY_VISIBILITY) close a
// direction that the screen-space test left open (the DO pass records it: HIDDEN), the
// occluder is real but no screen-space test found it. The camera knows where it is (the
// surface nearest the sky along its direction: unseen_occluder); where the eye sees that
// point it sends its own L_dir, elsewhere the mean L_dir of the visible senders around
// P, the ambient assumption of radiosity's ambient term (Cohen et al. 1988): an unseen
// surface is lit like the seen ones near it. One hidden direction, drawn uniformly,
// stands for all of a pixel's, each its share pi / N of the cosine-weighted hemisphere.
// Both read the prefiltered L_dir's coarsest level (SENDER_LEVELS > 1): without it (a
// blurred sender, bounce_prefilter off) nothing stands in for them.
//
// Clamps: d is clamped to at most r_max (the report's d in [0, 1], in units of r_max),
// and the patch's solid angle A_s cos(theta_s) / d^2 to at most the solid angle one
// sample stands for, 2 pi / N (before its weight against the cosine-distributed
// directions: sample_weight): a sender touching P would otherwise make the sum infinite.
#include "frame.glsl"
#include "gbuffer.glsl"
#include "color.glsl"
#include "tangent.glsl"
#include "occlusion.glsl"
#include "sky_cameras.glsl"

layout(set = 1, binding = 0) uniform sampler2D view_depth;
layout(set = 1, binding = 1) uniform sampler2D normals;
layout(set = 1, binding = 2) uniform sampler2D albedo;
// The senders' L_dir: raw (binding 3), or, when SENDER_BLURRED, the blurred DO ratio
// (binding 3) times the unoccluded diffuse term (binding 7).
layout(constant_id = 7) const bool SENDER_BLURRED = false;
layout(set = 1, binding = 3) uniform sampler2D sender_radiance;
layout(set = 1, binding = 4) uniform usampler2D occluder_mask;
layout(set = 1, binding = 5) uniform sampler2DArray sample_directions;
// The occluder test's depths (as the DO pass reads them).
layout(set = 1, binding = 6) uniform sampler2DArray depth_pyramid;
layout(set = 1, binding = 7) uniform sampler2D sender_diffuse;
// The sky cameras (SKY_VISIBILITY; the pyramid stands in, unread, without them).
layout(set = 1, binding = 8) uniform sampler2DArray sky_depths;

// Prefiltered senders (bounce_prefilter): with SENDER_LEVELS > 1 a raw sender's L_dir
// has mip levels (each the mean of the one above, premultiplied by the coverage of
// senders: ssdo.glsl), and a sample reads the level whose texels are about the size of
// the area its solid angle covers at the sender, as cone tracing does: the radiance
// the sample carries is then the mean over the cone it stands for rather than one
// texel's, which may be a hot spot under a light that the few samples per pixel hit or
// miss (the blotches of noise the blur could not remove). The solid angle is Delta
// omega over M^2: the blur merges the samples of the M x M pixels of the interleaved
// tile, which together take M^2 N directions. Under temporal accumulation also over
// the history cap: the pattern's frames (each a new shift of it) take cap times as many directions
// again, so each stands for a cone that much narrower, and a cone as wide as one
// frame's spread every sender over neighbours the converged image resolves (the
// default scene, 2x2 directions over 8 frames: FLIP 0.0810 -> 0.0803, seeds 1-4).
// Within one frame the narrower cone is noisier; the frames average that. (The cap,
// not the pixel's own history length: the image a history converges to is the same
// whatever its age, and the bounce does not read the history. While the view moves the
// cone is one frame's: frame.bounce_cone_frames, uniforms.rs.)
layout(constant_id = 19) const int SENDER_LEVELS = 1;

// Three numbers uniform in [0, 1) for pixel px, new with each pattern seed and each
// frame under temporal accumulation (frame.noise_seed): the pcg3d hash of Jarzynski and Olano
// ("Hash Functions for GPU Rendering", JCGT 2020). Sample i takes them moved along the
// R3 sequence (sample_random): one hash per pixel rather than per sample.
vec3 pixel_random(ivec2 px) {
    uvec3 v = uvec3(uvec2(px), frame.noise_seed);
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> 16u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return vec3(v >> 8u) * (1.0 / 16777216.0);
}

vec3 sample_random(vec3 pixel, int i) {
    return fract(pixel + float(i) * vec3(0.8191725, 0.6710436, 0.5497005));
}

// The mip level of the sender radiance for a sender at view depth `sender_depth`, a
// distance `dist` from P, whose normal makes cosine `cos_v` with the view ray: the one
// whose texels are as wide as the footprint's narrowest extent on screen (the cone of
// the sample's solid angle meets the sender in an ellipse that the view foreshortens by
// cos_v across the surface), so that a texel does not reach past a surface seen at a
// grazing angle onto what lies beside it: the cone's width alone brightened the default
// scene's back wall, already too bright, with its side walls' hot spots (docs/design/algorithm.md). The
// level is fractional: the lookup draws between the two around it, so that neighbouring
// receivers whose footprints differ a little read radiance that differs a little.
float sender_level(float sender_depth, float dist, float cos_v) {
    // bounce_cone_frames >= 1 (1 without accumulation: uniforms.rs).
    float omega = frame.delta_omega / (frame.tile * frame.tile * frame.bounce_cone_frames);
    // The world size of one full-resolution pixel at the sender's depth (> 0: the
    // sender is a surface, its depth at least the near plane).
    float pixel = 2.0 * frame.tan_half_fov * sender_depth * frame.inv_viewport_size.y;
    float footprint = sqrt(omega) * dist * cos_v / pixel;
    // In texels of level 0 (half-sized at half resolution); max() keeps log2 finite.
    float texels = max(footprint * (HALF_RESOLUTION ? 0.5 : 1.0), 1.0);
    return min(log2(texels), float(SENDER_LEVELS - 1));
}

layout(location = 0) out vec4 out_lind;

// N (the sample array's layers), so that the loops below have bounds the compiler
// knows and the one over samples past the record, which has none up to 16 samples,
// compiles away (2 x 2 directions at 640 x 360: the pass 6.3-7.0 against 7.9-8.0 ms in
// alternated benches; at 2 x 4 no difference could be measured).
layout(constant_id = 11) const int KERNEL_SAMPLES = 64;
// The record's 32-bit words that hold the first N samples (one bit, or one nibble with
// several points per direction, per sample).
const int RECORDED_IN_USE = KERNEL_SAMPLES < RECORDED_SAMPLES ? KERNEL_SAMPLES : RECORDED_SAMPLES;
const int RECORD_WORDS = DIRECTION_STEPS == 1 ? (RECORDED_IN_USE + 31) / 32 : (RECORDED_IN_USE + 7) / 8;

// The weight of sample s against a direction uniform in solid angle, the report's: the
// directions are cosine-distributed (density cos(theta) / pi against 1 / (2 pi):
// samples.rs), so a sample at cos(theta) stands for 1 / (2 cos(theta)) of the solid
// angle 2 pi / N a uniform one stands for, and equation 3's sum (patch or solid angle
// alike) keeps the expectation it had over uniform directions. The sender is the
// surface in front of the occluded point, seen a little higher above the horizon than
// the sample's direction: below cos(theta) = 1/8 (the 1.6 % of directions within 7
// degrees of the horizon) the weight is held at 4, so that a grazing sample cannot blow
// the sum up. s.w = lambda >= 0.05 (samples.rs MIN_STEP).
float sample_weight(vec4 s) {
    float cos_theta = s.z / s.w;
    return 0.5 / max(cos_theta, 0.125);
}

vec3 sender_radiance_at(ivec2 sender_px, vec4 sender_n, vec3 sender, float dist, vec3 u);

// Radiance times solid angle times cos(theta_r) that the surface at sender_px sends to P.
// `u`: the sample's random numbers (sample_random), for the prefiltered lookup.
vec3 sender_contribution(vec3 p, vec3 n, ivec2 sender_px, float depth, float radius, float area, float weight, vec3 u) {
    // Normal and depth in one fetch; a negative depth marks a surface whose object does
    // not send indirect light (the per-object bounce flag), zero the background.
    vec4 sender_n = texelFetch(normals, sender_px, 0);
    if (!sends_indirect(sender_n)) return vec3(0.0);
    // A sender in the guard band occludes (DO found it) but its L_dir is unknown: the DO
    // pass runs on the visible part only.
    if (!is_visible_pixel(sender_px)) return vec3(0.0);
    float sender_depth = depth_of(sender_n);
    vec3 sender = view_position(pixel_uv(sender_px), sender_depth);
    vec3 to_sender = sender - p;
    float d2 = dot(to_sender, to_sender);
    // A sender on P itself carries no direction.
    if (d2 <= 1e-12 * depth * depth) return vec3(0.0);
    vec3 w = to_sender * inversesqrt(d2);
    float cos_r = max(dot(n, w), 0.0);
    // Senders facing away from P send nothing towards it.
    float cos_s = max(dot(sender_n.xyz, -w), 0.0);
    float d2_clamped = min(d2, radius * radius);
    // What the sender stands for: the solid angle of the sample direction that found it
    // (the hemisphere's share of one of N samples, Delta omega, as the rendering equation
    // integrates; zero where the sender faces away), or an area A_s seen at its
    // distance, at most Delta omega. Blended by a 0/1 uniform rather than branched on
    // (lavapipe may recompile a shader for each value of a uniform in its control flow).
    float facing = cos_s > 0.0 ? 1.0 : 0.0;
    float max_solid_angle = frame.delta_omega;
    float solid_angle = weight * mix(min(area * cos_s / d2_clamped, max_solid_angle), max_solid_angle * facing, frame.bounce_solid_angle);
    return sender_radiance_at(sender_px, sender_n, sender, sqrt(d2), u) * (solid_angle * cos_r);
}

// The L_dir the sender at sender_px (its normal texel sender_n, its view position
// `sender`, a distance `dist` from P) sends: its texel's, or with prefiltered senders the
// mean over the sample's footprint there.
vec3 sender_radiance_at(ivec2 sender_px, vec4 sender_n, vec3 sender, float dist, vec3 u) {
    float sender_depth = depth_of(sender_n);
    vec3 l_pixel;
    if (SENDER_LEVELS > 1 && !SENDER_BLURRED) {
        // The sender pixel's centre in the image: a half-sized texel (x, y) holds pixel
        // (2x, 2y), so pixel p lies at texel coordinate p / 2 + 1/2.
        vec2 texel_pos = HALF_RESOLUTION ? vec2(sender_px) * 0.5 + 0.5 : vec2(sender_px) + 0.5;
        float cos_v = max(dot(sender_n.xyz, normalize(-sender)), 0.0);
        float lod = sender_level(sender_depth, dist, cos_v);
        // Stochastic trilinear filtering (Pharr et al., "Filtering after Shading with
        // Stochastic Texture Filtering", I3D 2024): one texel, drawn with the
        // probabilities of the trilinear weights, so that its expectation is the
        // trilinear lookup's (the blur averages the rest) at the cost of one fetch (a
        // trilinear textureLod made the bounce pass about 40 ms slower at 1280 x 720 on
        // lavapipe, for a little less error: docs/design/algorithm.md).
        // lod <= SENDER_LEVELS - 1, and fract is 0 there: the level stays in the chain.
        int level = int(lod) + (u.z < fract(lod) ? 1 : 0);
        // The levels are made of the part of level 0 the DO pass wrote (its window: the
        // visible pixels' texels), each from its origin, its size rounded down
        // (vk::mips::MipChain::of_window); level 0 is read inside the window too.
        ivec2 origin = HALF_RESOLUTION ? first_half_texel() : ivec2(frame.guard_band);
        ivec2 window = HALF_RESOLUTION ? last_half_texel() + 1 - origin : ivec2(frame.viewport_size) - 2 * frame.guard_band;
        ivec2 size = max(window >> level, ivec2(1));
        vec2 pos = (texel_pos - vec2(origin)) * (vec2(size) / vec2(window)) - 0.5;
        vec2 cell = floor(pos);
        ivec2 texel = clamp(ivec2(cell) + ivec2(lessThan(u.xy, pos - cell)), ivec2(0), size - 1);
        vec4 t = texelFetch(sender_radiance, texel + (level == 0 ? origin : ivec2(0)), level);
        // The mean over the block's senders. A block whose texels hold no sender (the
        // half-sized texel of a sender pixel may be the background beside it) sends
        // nothing; the floor of 1e-3 (a quarter of one texel in 256) keeps rgb / a
        // within the radiance of the texels averaged.
        l_pixel = t.a > 1e-3 ? t.rgb / t.a : vec3(0.0);
    } else {
        // A raw sender's L_dir is the DO pass's: at half resolution, the texel of the
        // sender's 2 x 2 block (the blurred ratio is always full-sized).
        ivec2 sender_texel = HALF_RESOLUTION && !SENDER_BLURRED ? sender_px >> 1 : sender_px;
        l_pixel = texelFetch(sender_radiance, sender_texel, 0).rgb;
    }
    if (SENDER_BLURRED) l_pixel *= texelFetch(sender_diffuse, sender_px, 0).rgb;
    return l_pixel;
}

// The unseen occluders' term needs the sky cameras and the prefiltered senders.
const bool FILL_UNSEEN = SKY_VISIBILITY && SENDER_LEVELS > 1 && !SENDER_BLURRED;

// The mean L_dir of the senders in the texel of prefiltered level `level` that holds
// pixel px (the levels cover the window the DO pass wrote, from its origin).
vec3 sender_mean(ivec2 px, int level) {
    vec2 texel_pos = HALF_RESOLUTION ? vec2(px) * 0.5 + 0.5 : vec2(px) + 0.5;
    ivec2 origin = HALF_RESOLUTION ? first_half_texel() : ivec2(frame.guard_band);
    ivec2 window = HALF_RESOLUTION ? last_half_texel() + 1 - origin : ivec2(frame.viewport_size) - 2 * frame.guard_band;
    ivec2 size = max(window >> level, ivec2(1));
    ivec2 texel = clamp(ivec2((texel_pos - vec2(origin)) * (vec2(size) / vec2(window))), ivec2(0), size - 1);
    vec4 t = texelFetch(sender_radiance, texel + (level == 0 ? origin : ivec2(0)), level);
    return t.a > 1e-3 ? t.rgb / t.a : vec3(0.0);
}

// What an unseen occluder is taken to send: the mean L_dir of the senders in the
// coarsest level's texel around pixel px (1/32 of the frame).
vec3 ambient_radiance(ivec2 px) {
    return sender_mean(px, SENDER_LEVELS - 1);
}

// What sample i sends to P (view position p, normal n) when the sky cameras close its
// direction and the screen-space test found nothing (tested again with the DO pass's
// jitter, sky_camera_test): zero if the cameras find it open after all. The occluder
// the camera found is the surface nearest the sky on the line through P along its
// direction d. Where the eye sees it, facing P, it sends its own L_dir; a surface that
// sends no indirect light sends nothing; elsewhere (hidden from the eye, outside the
// view, or its far side: a roof's top seen from under its gallery) the ambient radiance
// stands in. Either way for the direction's share pi / N of the cosine-weighted
// hemisphere.
vec3 unseen_occluder(vec3 p, vec3 n, Kernel kernel, ivec2 px, int i, vec3 ambient) {
    vec4 s = kernel_sample(sample_directions, kernel, i);
    vec3 p_world = (frame.inv_view * vec4(p, 1.0)).xyz;
    vec3 n_world = to_world_dir(n);
    vec3 w_world = to_world_dir(kernel.frame_n * (s.xyz / s.w));
    vec3 d;
    float gap;
    if (sky_camera_test(sky_depths, p_world, n_world, w_world, sky_hash2(uint(px.x) * 64u + uint(i), uint(px.y)), d, gap) > 0.5) {
        return vec3(0.0);
    }
    vec3 lifted = p_world + n_world * frame.sky_camera_offset;
    vec3 occluder = (frame.view * vec4(lifted + d * gap, 1.0)).xyz;
    // A surface the eye sees within two sky-camera texels (2R / texels wide) of the
    // occluder is taken as that occluder.
    float tolerance = 4.0 * frame.sky_sphere.w / frame.sky_camera_texels;
    vec3 l = ambient;
    ivec2 occluder_px;
    if (project_to_pixel(occluder, occluder_px) && is_visible_pixel(occluder_px)) {
        vec4 occluder_n = texelFetch(normals, occluder_px, 0);
        bool same = abs(depth_of(occluder_n) - (-occluder.z)) < tolerance;
        if (same && !sends_indirect(occluder_n)) {
            l = vec3(0.0);
        } else if (same && dot(occluder_n.xyz, p - occluder) > 0.0) {
            // Its L_dir at the coarsest level of the prefiltered chain, as the ambient's:
            // one drawn direction stands for all the hidden ones (below), and a finer
            // level's hot spot, times their count, made fireflies the blur could not
            // remove (the Cornell box against depth 3: FLIP 0.1196 at level 2 of 4,
            // 0.1045 at the coarsest).
            l = sender_mean(occluder_px, SENDER_LEVELS - 1);
        }
    }
    return l * (PI / float(KERNEL_SAMPLES));
}

void main() {
    Pixel q = current_pixel(view_depth);
    ivec2 px = q.px;
    vec2 uv = q.uv;
    float depth = q.depth;
    if (is_empty_depth(depth)) {
        out_lind = vec4(0.0);
        return;
    }
    vec3 rho = texelFetch(albedo, px, 0).rgb;
    vec3 n = texelFetch(normals, px, 0).xyz;
    vec3 p = view_position(uv, depth);
    Kernel kernel = kernel_at(px, n);
    mat3 frame_n = kernel.frame_n;
    ivec2 tile_px = kernel.tile_px;
    float radius = kernel.radius;
    float area = frame.bounce_area;
    uvec2 record = texelFetch(occluder_mask, q.out_px, 0).xy;
    vec3 random = SENDER_LEVELS > 1 ? pixel_random(px) : vec3(0.0);
    vec3 sum = vec3(0.0);
    vec3 ambient = FILL_UNSEEN ? ambient_radiance(px) : vec3(0.0);
    uvec2 hidden_bits = uvec2(0u);
    // The samples the screen-space test found occluded, for the unseen occluders' term
    // (bit i: sample i, the first 64).
    uvec2 screen_occluded = uvec2(0u);
    // Visit only the samples DO recorded as occluded: their pixels are known to hold the
    // occluder, so no depth test is needed (findLSB walks the set bits or nibbles). Only
    // the record's words that hold samples are read.
    for (int word = 0; word < RECORD_WORDS; ++word) {
        uint bits = record[word];
        if (DIRECTION_STEPS > 1) {
            // The hidden samples apart (nibble HIDDEN, all four bits set: bit 4k of
            // hidden_bits for nibble k), for the one drawn below.
            uint hidden = bits & (bits >> 1) & (bits >> 2) & (bits >> 3) & 0x11111111u;
            hidden_bits[word] = hidden;
            bits &= ~(hidden * 15u);
        }
        while (bits != 0u) {
            int low = findLSB(bits);
            int i;
            int step = 0;
            if (DIRECTION_STEPS == 1) {
                i = low + 32 * word;
                bits &= bits - 1u;
            } else {
                int nibble = low >> 2;
                i = nibble + 8 * word;
                step = int((bits >> uint(4 * nibble)) & 15u) - 1;
                bits &= ~(15u << uint(4 * nibble));
            }
            screen_occluded[i >> 5] |= 1u << uint(i & 31);
            vec4 s = kernel_sample(sample_directions, kernel, i);
            float weight = sample_weight(s);
            vec3 offset = frame_n * s.xyz;
            // The point DO found occluded: the nearest along the direction (the first
            // surface it meets). Inside the G-buffer its pixel holds the sender; outside
            // it, the wide view found it, and its L_dir is unknown: it sends nothing.
            vec3 sender_point = DIRECTION_STEPS == 1 ? p + offset * radius : direction_position(p, offset * (1.0 / s.w), s.w, radius, step);
            ivec2 sender_px;
            if (!project_to_pixel(sender_point, sender_px)) continue;
            sum += sender_contribution(p, n, sender_px, depth, radius, area, weight, sample_random(random, i));
        }
    }
    if (FILL_UNSEEN && DIRECTION_STEPS > 1) {
        // One of the hidden samples the DO pass recorded, drawn uniformly, stands for
        // all of them (its term times their count: the same expectation), so that the
        // pass looks one unseen occluder up per pixel, not one per hidden direction (the
        // default frame's bounce pass took 56 ms against 44, the blur and the tile
        // average the rest).
        int count0 = bitCount(hidden_bits.x);
        int total = count0 + bitCount(hidden_bits.y);
        if (total > 0) {
            int pick = min(int(sample_random(random, 61).x * float(total)), total - 1);
            int word = pick < count0 ? 0 : 1;
            uint bits = hidden_bits[word];
            for (int k = word == 0 ? pick : pick - count0; k > 0; --k) bits &= bits - 1u;
            int i = (findLSB(bits) >> 2) + 8 * word;
            sum += float(total) * unseen_occluder(p, n, kernel, px, i, ambient);
        }
    }
    // Samples past the record are tested here (none unless N exceeds it).
    for (int i = RECORDED_SAMPLES; i < KERNEL_SAMPLES; ++i) {
        vec4 s = kernel_sample(sample_directions, kernel, i);
        float weight = sample_weight(s);
        ivec2 sender_px;
        int step;
        // A sender only the wide view sees (pixel -1) sends nothing.
        if (direction_occluded(depth_pyramid, px, p, frame_n * s.xyz, s.w, radius, sender_px, step)) {
            if (i < 64) screen_occluded[i >> 5] |= 1u << uint(i & 31);
            if (sender_px.x >= 0) sum += sender_contribution(p, n, sender_px, depth, radius, area, weight, sample_random(random, i));
        } else if (FILL_UNSEEN && DIRECTION_STEPS > 1) {
            // Past the record DO marked no hidden samples: tested here.
            sum += unseen_occluder(p, n, kernel, px, i, ambient);
        }
    }
    if (FILL_UNSEEN && DIRECTION_STEPS == 1) {
        // One point per direction records no hidden samples: the first 64 the screen
        // test left open are tested against the sky cameras here.
        for (int i = 0; i < KERNEL_SAMPLES && i < 64; ++i) {
            if ((screen_occluded[i >> 5] & (1u << uint(i & 31))) != 0u) continue;
            sum += unseen_occluder(p, n, kernel, px, i, ambient);
        }
    }
    out_lind = vec4(safe_radiance(rho / PI * sum), 1.0);
}
