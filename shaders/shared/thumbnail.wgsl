// Shared by the thumbnail renderer's vertex and fragment stages. Twin: ThumbnailCamera.
struct Camera {
    view_proj: mat4x4<f32>,
    // Towards the light (xyz), ambient share (w).
    light: vec4<f32>,
    // The eye position (xyz), for a rim term.
    eye: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
}

// Skinning matrices of a glTF hand: bind pose (hand frame) to posed (object frame),
// one per skin joint. Twin: ThumbnailJoints.
struct Joints {
    matrices: array<mat4x4<f32>, 32>,
}
