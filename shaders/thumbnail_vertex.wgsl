// Thumbnails: the object and the posed hand, lit. Vertex stage.
// Host: render::thumbnail. CPU reference: none (a picture); tests compare PNG bytes.

#import thumbnail

@group(0) @binding(0) var<uniform> camera: Camera;

@vertex
fn main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) colour: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.colour = colour;
    return out;
}
