// The metric's sensor part per candidate: one invocation per candidate, over its
// sensor readings and the hand's antagonistic pairs (paper eq. 5-6), plus the posture
// terms. Its total is a lower bound of M, since the collision terms only add: the
// collide kernel skips a candidate whose bound it reaches, and score.wgsl adds the
// collision terms. Until then `depth` holds the sensors' depths summed, in metres.
// CPU twin: eval::cpu::score with no collision readings (metric::score). Host:
// eval::gpu.

#import evaluator

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> hand: Hand;
@group(0) @binding(2) var<storage, read> centres: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> readings: array<SensorReading>;
@group(0) @binding(4) var<storage, read> posture_terms: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> records: array<Record>;

// As metric::pair_angles: atan2 of |u x n| and u . n, well conditioned near 0.
fn angle_between(u: vec3<f32>, n: vec3<f32>) -> f32 {
    return atan2(length(cross(u, n)), dot(u, n));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let cand = gid.x + gid.y * params.row_stride;
    if cand >= params.candidates {
        return;
    }
    let first = cand * params.sensors;
    var rec = Record(0.0, 0.0, 0.0, 0.0, 0.0, 0u, 0.0, 0u, 0.0, 0u, 0u, 0u, 0u, 0.0, 0u, 0.0, 0.0, 0u);
    for (var k = 0u; k < params.pairs; k++) {
        let e = hand.pairs[k / 2u];
        var i = e.x;
        var j = e.y;
        if k % 2u == 1u {
            i = e.z;
            j = e.w;
        }
        let a = readings[first + i];
        let b = readings[first + j];
        let ra = centres[first + i].w;
        let rb = centres[first + j].w;
        let ga = max(a.closest.w - ra, 0.0);
        let gb = max(b.closest.w - rb, 0.0);
        let line = b.closest.xyz - a.closest.xyz;
        let len = length(line);
        var ai = 1.57079632679;
        var aj = 1.57079632679;
        if len >= 1e-6 {
            let u = line / len;
            ai = angle_between(u, -a.normal);
            aj = angle_between(-u, -b.normal);
        }
        rec.distance += (ga + gb) / params.distance_unit_m;
        rec.angle += ai + aj;
        let pa = penetrates(ra - a.closest.w, params);
        let pb = penetrates(rb - b.closest.w, params);
        rec.penetration += params.penetration_penalty * (f32(pa) + f32(pb));
        if ai < params.cone_angle && aj < params.cone_angle {
            rec.pairs_in_cone += 1u;
            let ta = ga <= params.contact_tolerance_m && !pa;
            let tb = gb <= params.contact_tolerance_m && !pb;
            if ta && tb {
                rec.stable_pairs += 1u;
            }
        }
    }
    var depth = 0.0;
    var groups = 0u;
    for (var s = 0u; s < params.sensors; s++) {
        let r = readings[first + s];
        let radius = centres[first + s].w;
        rec.flags |= r.flags & (FLAG_STACK_OVERFLOW | FLAG_BUDGET);
        let d = max(radius - r.closest.w, 0.0);
        if penetrates(radius - r.closest.w, params) {
            rec.penetrating += 1u;
            depth += d;
        }
        rec.max_penetration_m = max(rec.max_penetration_m, d);
        if max(r.closest.w - radius, 0.0) <= params.contact_tolerance_m {
            rec.contacts += 1u;
            groups |= 1u << hand.sensor_info[s].y;
        }
    }
    rec.hand_penetration_m = rec.max_penetration_m;
    rec.depth = depth;
    rec.contact_groups = countOneBits(groups);
    let terms = posture_terms[cand];
    rec.joint_limit = params.joint_limit_weight * terms.x;
    rec.joints_out_of_range = u32(terms.y);
    if params.has_model != 0u && params.dims > 0u {
        rec.log_density = terms.z;
        if !(terms.z >= params.log_tau) {
            var excess = params.log_tau - terms.z;
            if !(excess <= MAX_INFEASIBLE_EXCESS) {
                excess = MAX_INFEASIBLE_EXCESS;
            }
            rec.feasibility = params.infeasible_penalty + params.feasibility_slope * excess;
        }
    }
    let scaled = params.depth_weight * depth / params.distance_unit_m;
    rec.total = rec.distance + rec.angle + rec.penetration + scaled + rec.joint_limit + rec.feasibility;
    records[cand] = rec;
}
