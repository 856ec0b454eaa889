// Thumbnails of a skinned glTF hand: linear blend skinning on the GPU, four joints
// per vertex. Vertex stage; the fragment stage is thumbnail_fragment.
// Host: render::thumbnail (Thumbnailer::render_skinned).

#import thumbnail

@group(0) @binding(0) var<uniform> camera: Camera;
@group(0) @binding(1) var<uniform> joints: Joints;

@vertex
fn main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) joint: vec4<u32>,
    @location(3) weight: vec4<f32>,
) -> VertexOut {
    let m = joints.matrices[min(joint.x, 31u)] * weight.x + joints.matrices[min(joint.y, 31u)] * weight.y
        + joints.matrices[min(joint.z, 31u)] * weight.z + joints.matrices[min(joint.w, 31u)] * weight.w;
    let world = m * vec4<f32>(position, 1.0);
    var out: VertexOut;
    out.clip = camera.view_proj * world;
    out.world = world.xyz;
    out.normal = normalize((m * vec4<f32>(normal, 0.0)).xyz);
    out.colour = vec3<f32>(0.90, 0.62, 0.48);
    return out;
}
