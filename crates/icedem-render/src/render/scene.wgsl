// The viewer's scene: particles as ray-traced sphere impostors, the structure and the water
// as flat-shaded triangles. Mirrors nothing on the CPU; render/mod.rs owns the buffers.

struct Camera {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // Direction to the light in view space (w unused).
    light: vec4<f32>,
    // x: 1 for orthographic, y: 1 for lighting, z: ambient share, w: unused.
    params: vec4<f32>,
};

struct Mesh {
    // World offset of the mesh (the structure's displacement) [m] (w unused).
    offset: vec4<f32>,
    // Linear RGB and alpha.
    color: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;
@group(1) @binding(0) var<uniform> mesh: Mesh;

fn linear_from_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// Ambient plus Lambert from the light, plus a small highlight; `n` and `v` in view space.
fn shade(base: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    if (cam.params.y < 0.5) {
        return base;
    }
    let l = normalize(cam.light.xyz);
    let ambient = cam.params.z;
    let diffuse = max(dot(n, l), 0.0);
    let r = reflect(-l, n);
    let spec = pow(max(dot(r, v), 0.0), 32.0) * 0.15;
    return base * (ambient + (1.0 - ambient) * diffuse) + vec3<f32>(spec);
}

struct SphereOut {
    @builtin(position) clip: vec4<f32>,
    // The quad's point in view space.
    @location(0) q: vec3<f32>,
    @location(1) @interpolate(flat) centre: vec3<f32>,
    @location(2) @interpolate(flat) radius: f32,
    @location(3) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_sphere(
    @builtin(vertex_index) vi: u32,
    @location(0) centre_radius: vec4<f32>,
    @location(1) color: vec4<f32>,
) -> SphereOut {
    // Two triangles of a quad: (-1,-1) (1,-1) (1,1) / (-1,-1) (1,1) (-1,1).
    var corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
        vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0),
    );
    let c = (cam.view * vec4<f32>(centre_radius.xyz, 1.0)).xyz;
    let r = centre_radius.w;
    // In perspective the silhouette is the tangent cone's circle, wider than r in the
    // centre's plane by d / sqrt(d² − r²); orthographic views need r.
    var half = r;
    if (cam.params.x < 0.5) {
        let d2 = dot(c, c);
        half = r * sqrt(d2 / max(d2 - r * r, 1e-12 * d2));
    }
    var out: SphereOut;
    let q = c + vec3<f32>(corners[vi] * half, 0.0);
    out.clip = cam.proj * vec4<f32>(q, 1.0);
    out.q = q;
    out.centre = c;
    out.radius = r;
    out.color = vec4<f32>(linear_from_srgb(color.rgb), color.a);
    return out;
}

struct FragOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

@fragment
fn fs_sphere(in: SphereOut) -> FragOut {
    // The viewing ray through this pixel, in view space.
    var o = vec3<f32>(0.0);
    var d = normalize(in.q);
    if (cam.params.x > 0.5) {
        o = vec3<f32>(in.q.xy, 0.0);
        d = vec3<f32>(0.0, 0.0, -1.0);
    }
    // |o + s d − c|² = r²: s² − 2 s (d·(c − o)) + |c − o|² − r² = 0.
    let oc = in.centre - o;
    let b = dot(d, oc);
    let disc = b * b - (dot(oc, oc) - in.radius * in.radius);
    if (disc < 0.0) {
        discard;
    }
    let s = b - sqrt(disc);
    let p = o + s * d;
    let n = (p - in.centre) / in.radius;
    var out: FragOut;
    out.color = vec4<f32>(shade(in.color.rgb, n, -d), 1.0);
    let clip = cam.proj * vec4<f32>(p, 1.0);
    out.depth = clip.z / clip.w;
    return out;
}

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_mesh(@location(0) pos: vec3<f32>, @location(1) normal: vec3<f32>) -> MeshOut {
    var out: MeshOut;
    let v = cam.view * vec4<f32>(pos + mesh.offset.xyz, 1.0);
    out.clip = cam.proj * v;
    out.view_pos = v.xyz;
    out.normal = (cam.view * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    var v = normalize(-in.view_pos);
    if (cam.params.x > 0.5) {
        v = vec3<f32>(0.0, 0.0, 1.0);
    }
    // Two-sided: a face seen from behind is lit as its front.
    var n = normalize(in.normal);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    return vec4<f32>(shade(mesh.color.rgb, n, v), mesh.color.a);
}

// The window's copy of a picture (render/mod.rs, `Target`): egui samples its textures as
// sRGB-encoded bytes, so the scene's sRGB target is copied texel for texel into a plain
// Rgba8Unorm one, encoded here.
@group(0) @binding(0) var picture: texture_2d<f32>;

fn srgb_from_linear(c: vec3<f32>) -> vec3<f32> {
    let x = max(c, vec3<f32>(0.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

// One triangle that covers the target: (-1, -1), (3, -1), (-1, 3).
@vertex
fn vs_blit(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    let x = f32((vi << 1u) & 2u);
    let y = f32(vi & 2u);
    return vec4<f32>(2.0 * x - 1.0, 2.0 * y - 1.0, 0.0, 1.0);
}

@fragment
fn fs_blit(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(picture, vec2<i32>(p.xy), 0);
    return vec4<f32>(srgb_from_linear(c.rgb), c.a);
}
