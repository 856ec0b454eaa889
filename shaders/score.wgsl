// The grasp metric per candidate: one invocation per candidate, over its sensor
// readings and the hand's antagonistic pairs (paper eq. 5-6), plus the posture terms.
// CPU twin: eval::cpu::score (metric::score). Host: eval::gpu.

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
    var rec = Record(0.0, 0.0, 0.0, 0.0, 0u, 0.0, 0u, 0u, 0u, 0u, 0.0, 0u, 0.0, 0.0, 0u, 0u);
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
        let ga = max(a.closest.w - centres[first + i].w, 0.0);
        let gb = max(b.closest.w - centres[first + j].w, 0.0);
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
        let pa = (a.flags & FLAG_PENETRATING) != 0u || a.closest.w < params.penetration_margin_m;
        let pb = (b.flags & FLAG_PENETRATING) != 0u || b.closest.w < params.penetration_margin_m;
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
    var groups = 0u;
    for (var s = 0u; s < params.sensors; s++) {
        let r = readings[first + s];
        rec.flags |= r.flags & (FLAG_STACK_OVERFLOW | FLAG_BUDGET);
        if (r.flags & FLAG_PENETRATING) != 0u || r.closest.w < params.penetration_margin_m {
            rec.penetrating += 1u;
            rec.max_penetration_m = max(rec.max_penetration_m, -r.closest.w);
        }
        if max(r.closest.w - centres[first + s].w, 0.0) <= params.contact_tolerance_m {
            rec.contacts += 1u;
            groups |= 1u << hand.sensor_info[s].y;
        }
    }
    rec.contact_groups = countOneBits(groups);
    let terms = posture_terms[cand];
    rec.joint_limit = params.joint_limit_weight * terms.x;
    rec.joints_out_of_range = u32(terms.y);
    if params.has_model != 0u && params.dims > 0u {
        rec.log_density = terms.z;
        if !(terms.z >= params.log_tau) {
            rec.feasibility = params.infeasible_penalty;
        }
    }
    rec.total = rec.distance + rec.angle + rec.penetration + rec.joint_limit + rec.feasibility;
    records[cand] = rec;
}
