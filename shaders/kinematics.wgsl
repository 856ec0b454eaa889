// Candidates to sensor centres and collision cores: one invocation per candidate.
// Reprojects grasp-space coordinates to a posture (paper eq. 2) when the candidates
// carry them, runs the forward kinematics, places the hand by its wrist pose (sensor
// centres, each segment's core from its joint to the next joint or tip, the palm's
// quadrilateral), and computes the posture's range-of-motion excess and GMM
// log-density.
// CPU twin: eval::cpu::kinematics. Host: eval::gpu.

#import evaluator

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> hand: Hand;
// PCA mean (45), components (dims x 45), then per GMM component: mean (MAX_DIMS),
// lower Cholesky factor (MAX_DIMS x MAX_DIMS, row-major), log of weight x normaliser.
@group(0) @binding(2) var<storage, read> model: array<f32>;
@group(0) @binding(3) var<storage, read> candidates: array<f32>;
// Per (candidate, sensor): centre (xyz) and radius (w), object frame.
@group(0) @binding(4) var<storage, read_write> centres: array<vec4<f32>>;
// Per candidate: (range excess in radians, joints out of range, log-density, -).
@group(0) @binding(5) var<storage, read_write> posture_terms: array<vec4<f32>>;
// Per (candidate, primitive), four points (xyz): a segment's two ends (then repeated),
// or the palm's four corners; object frame.
@group(0) @binding(6) var<storage, read_write> cores: array<vec4<f32>>;

// Twin: space::gmm::PACKED_STRIDE.
const COMPONENT_STRIDE: u32 = MAX_DIMS + MAX_DIMS * MAX_DIMS + 1u;

fn log_density(x: array<f32, 10>) -> f32 {
    let base = POSTURE + params.dims * POSTURE;
    var logs: array<f32, 16>;
    var best = -3.4e38;
    for (var c = 0u; c < params.components; c++) {
        let o = base + c * COMPONENT_STRIDE;
        var y: array<f32, 10>;
        var m = 0.0;
        for (var i = 0u; i < params.dims; i++) {
            var s = 0.0;
            for (var k = 0u; k < i; k++) {
                s += model[o + MAX_DIMS + i * MAX_DIMS + k] * y[k];
            }
            y[i] = (x[i] - model[o + i] - s) / model[o + MAX_DIMS + i * MAX_DIMS + i];
            m += y[i] * y[i];
        }
        logs[c] = model[o + MAX_DIMS + MAX_DIMS * MAX_DIMS] - 0.5 * m;
        best = max(best, logs[c]);
    }
    var sum = 0.0;
    for (var c = 0u; c < params.components; c++) {
        sum += exp(logs[c] - best);
    }
    return best + log(sum);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let cand = gid.x + gid.y * params.row_stride;
    if cand >= params.candidates {
        return;
    }
    let base = cand * params.stride;
    var posture: array<f32, 45>;
    var coords: array<f32, 10>;
    var intrinsics = POSTURE;
    if params.dims == 0u {
        for (var k = 0u; k < POSTURE; k++) {
            posture[k] = candidates[base + k];
        }
    } else {
        intrinsics = params.dims;
        for (var i = 0u; i < params.dims; i++) {
            coords[i] = candidates[base + i];
        }
        for (var k = 0u; k < POSTURE; k++) {
            var v = model[k];
            for (var i = 0u; i < params.dims; i++) {
                v += model[POSTURE + i * POSTURE + k] * coords[i];
            }
            posture[k] = v;
        }
    }
    let w = base + intrinsics;
    let wrist_r = exp_map(vec3<f32>(candidates[w], candidates[w + 1u], candidates[w + 2u]));
    let wrist_t = vec3<f32>(candidates[w + 3u], candidates[w + 4u], candidates[w + 5u]);

    // Forward kinematics, as Hand::forward.
    var positions: array<vec3<f32>, 15>;
    var rotations: array<mat3x3<f32>, 15>;
    var excess = 0.0;
    var out_of_range = 0.0;
    for (var d = 0u; d < 5u; d++) {
        var p = vec3<f32>(0.0);
        var r = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
        var rest = vec3<f32>(0.0);
        for (var k = 0u; k < 3u; k++) {
            let j = 3u * d + k;
            let jr = hand.joint_rest[j].xyz;
            let e = vec3<f32>(posture[3u * j], posture[3u * j + 1u], posture[3u * j + 2u]);
            p += r * (jr - rest);
            r = r * exp_map(e);
            rest = jr;
            positions[j] = p;
            rotations[j] = r;
            // Range of motion, as Hand::range_excess.
            let g0 = hand.ranges[2u * j];
            let g1 = hand.ranges[2u * j + 1u];
            let cf = dot(e, hand.axes[3u * j].xyz);
            let ca = dot(e, hand.axes[3u * j + 1u].xyz);
            let ct = dot(e, hand.axes[3u * j + 2u].xyz);
            let x = max(g0.x - cf, 0.0) + max(cf - g0.y, 0.0) + max(g0.z - ca, 0.0) + max(ca - g0.w, 0.0)
                + max(g1.x - ct, 0.0) + max(ct - g1.y, 0.0);
            if x > 0.0 {
                out_of_range += 1.0;
            }
            excess += x;
        }
    }
    // Collision cores, as Collision::place.
    for (var j = 0u; j < JOINTS; j++) {
        let a = positions[j];
        var b = vec3<f32>(0.0);
        if j % 3u == 2u {
            b = a + rotations[j] * (hand.tips[j / 3u].xyz - hand.joint_rest[j].xyz);
        } else {
            b = positions[j + 1u];
        }
        let wa = wrist_r * a + wrist_t;
        let wb = wrist_r * b + wrist_t;
        let o = 4u * (cand * PRIMITIVES + j);
        cores[o] = vec4<f32>(wa, 0.0);
        cores[o + 1u] = vec4<f32>(wb, 0.0);
        cores[o + 2u] = vec4<f32>(wb, 0.0);
        cores[o + 3u] = vec4<f32>(wa, 0.0);
    }
    for (var i = 0u; i < 4u; i++) {
        cores[4u * (cand * PRIMITIVES + JOINTS) + i] = vec4<f32>(wrist_r * hand.palm[i].xyz + wrist_t, 0.0);
    }
    for (var s = 0u; s < params.sensors; s++) {
        let info = hand.sensor_info[s];
        let rest = hand.sensor_rest[s];
        var c = rest.xyz;
        if info.x > 0u {
            let j = info.x - 1u;
            c = positions[j] + rotations[j] * (rest.xyz - hand.joint_rest[j].xyz);
        }
        centres[cand * params.sensors + s] = vec4<f32>(wrist_r * c + wrist_t, rest.w);
    }
    // The log-density of grasp-space candidates (postures given directly have none).
    var density = 0.0;
    if params.has_model != 0u && params.dims > 0u {
        density = log_density(coords);
    }
    posture_terms[cand] = vec4<f32>(excess, out_of_range, density, 0.0);
}
