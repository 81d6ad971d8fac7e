// Lit meshes and the ground grid. Written for the WebGL2 baseline: uniform buffers only.

struct Frame {
    clip_from_world: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: direction towards the light; w: 1.0 when the target needs manual sRGB encoding.
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

fn encode_output(linear: vec3<f32>) -> vec4<f32> {
    if (frame.light.w > 0.5) {
        return vec4<f32>(pow(clamp(linear, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(1.0 / 2.2)), 1.0);
    }
    return vec4<f32>(linear, 1.0);
}

struct MeshIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
};

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
};

@vertex
fn mesh_vs(v: MeshIn) -> MeshOut {
    var out: MeshOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn mesh_fs(f: MeshOut) -> @location(0) vec4<f32> {
    let n = normalize(f.normal);
    let l = normalize(frame.light.xyz);
    let v = normalize(frame.eye.xyz - f.world);
    let diffuse = max(dot(n, l), 0.0);
    // Hemispheric ambient: sky above, ground bounce below.
    let ambient = mix(vec3<f32>(0.18, 0.16, 0.14), vec3<f32>(0.32, 0.36, 0.42), 0.5 + 0.5 * n.y);
    let h = normalize(l + v);
    let specular = pow(max(dot(n, h), 0.0), 32.0) * 0.15;
    let lit = f.color * (ambient + 0.85 * diffuse) + vec3<f32>(specular);
    return encode_output(lit);
}

// Marks drawn in their own colour, unlit: the trajectory on the ground and the skeleton overlay.
@fragment
fn flat_fs(f: MeshOut) -> @location(0) vec4<f32> {
    return encode_output(f.color);
}

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn ground_vs(@location(0) position: vec3<f32>) -> GroundOut {
    var out: GroundOut;
    out.clip = frame.clip_from_world * vec4<f32>(position, 1.0);
    out.world = position;
    return out;
}

fn grid_line(coord: vec2<f32>, spacing: f32) -> f32 {
    let c = coord / spacing;
    let d = abs(fract(c - 0.5) - 0.5) / fwidth(c);
    return 1.0 - min(min(d.x, d.y), 1.0);
}

@fragment
fn ground_fs(f: GroundOut) -> @location(0) vec4<f32> {
    let base = vec3<f32>(0.36, 0.37, 0.38);
    let minor = grid_line(f.world.xz, 0.25) * 0.25;
    let major = grid_line(f.world.xz, 1.0) * 0.6;
    let line = max(minor, major);
    let fade = clamp(1.0 - length(f.world.xz - frame.eye.xz) / 30.0, 0.0, 1.0);
    let sky = vec3<f32>(0.40, 0.47, 0.55);
    let ground = mix(base, vec3<f32>(0.16, 0.17, 0.19), line);
    return encode_output(mix(sky, ground, fade));
}
