// Thumbnails: the object and the posed hand, lit. Fragment stage: two-sided Lambert
// with an ambient share and a soft rim.
// Host: render::thumbnail.

#import thumbnail

@group(0) @binding(0) var<uniform> camera: Camera;

@fragment
fn main(in: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    let v = normalize(camera.eye.xyz - in.world);
    if dot(n, v) < 0.0 {
        n = -n;
    }
    let diffuse = max(dot(n, normalize(camera.light.xyz)), 0.0);
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.15;
    let shade = camera.light.w + (1.0 - camera.light.w) * diffuse + rim;
    return vec4<f32>(in.colour * shade, 1.0);
}
