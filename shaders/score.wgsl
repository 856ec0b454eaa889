// The grasp metric per candidate: one invocation per candidate, the collision terms
// added to the sensor part score_sensors.wgsl wrote (whose `depth` holds the sensors'
// depths summed, in metres).
// CPU twin: eval::cpu::score (metric::score). Host: eval::gpu.

#import evaluator

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> hand: Hand;
@group(0) @binding(2) var<storage, read> collisions: array<CollisionReading>;
@group(0) @binding(3) var<storage, read_write> records: array<Record>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let cand = gid.x + gid.y * params.row_stride;
    if cand >= params.candidates {
        return;
    }
    var rec = records[cand];
    var depth = rec.depth;
    for (var k = 0u; k < params.primitives; k++) {
        let c = collisions[cand * params.primitives + k];
        let radius = hand.primitive_radius[k / 4u][k % 4u];
        rec.flags |= c.flags & (FLAG_STACK_OVERFLOW | FLAG_BUDGET);
        let d = max(radius - c.signed_distance, 0.0);
        if penetrates(radius - c.signed_distance, params) {
            rec.colliding += 1u;
            rec.penetration += params.penetration_penalty;
            depth += d;
        }
        rec.hand_penetration_m = max(rec.hand_penetration_m, d);
    }
    rec.depth = params.depth_weight * depth / params.distance_unit_m;
    rec.total = rec.distance + rec.angle + rec.penetration + rec.depth + rec.joint_limit + rec.feasibility;
    records[cand] = rec;
}
