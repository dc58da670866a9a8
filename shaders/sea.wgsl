// The sky and the sea in one full-screen pass: each pixel's ray either meets the sea plane (waves, a metric grid
// for scale, fog) and writes that depth, or shows the sky at infinite depth. It also clears the viewport's depth.

struct SeaOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> SeaOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let p = uv * 2.0 - 1.0;
    var out: SeaOut;
    out.clip = vec4<f32>(p, 0.0, 1.0);
    out.ndc = p;
    return out;
}

struct SeaFrag {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

fn grid_line(coord: vec2<f32>, spacing: f32, width: f32) -> f32 {
    let c = coord / spacing;
    let fw = max(fwidth(c), vec2<f32>(1e-6));
    let d = abs(fract(c - 0.5) - 0.5) / fw;
    let line = 1.0 - min(min(d.x, d.y) / width, 1.0);
    // fade out where the cells shrink below a few pixels (no moiré)
    return line * (1.0 - smoothstep(0.08, 0.3, max(fw.x, fw.y)));
}

@fragment
fn fs_main(in: SeaOut) -> SeaFrag {
    let pn4 = view.world_from_clip * vec4<f32>(in.ndc, 1.0, 1.0);
    let pf4 = view.world_from_clip * vec4<f32>(in.ndc, 0.001, 1.0);
    let pn = pn4.xyz / pn4.w;
    let pf = pf4.xyz / pf4.w;
    let dir = normalize(pf - pn);
    let eye = view.eye.xyz;
    let sea = view.eye.w;
    let down = min(dir.z, -1e-5);
    let t = (sea - eye.z) / down;
    let hit = eye + dir * t;
    let dist = t;

    // waves: a few travelling sines give a normal; their amplitude fades with distance (no shimmer)
    let p = hit.xy;
    let time = view.fog.z;
    let fade = exp(-dist / 900.0);
    var g = vec2<f32>(0.0);
    let d1 = vec2<f32>(0.8, 0.6);
    let d2 = vec2<f32>(-0.3, 0.95);
    let d3 = vec2<f32>(0.95, -0.3);
    g += d1 * 0.10 * cos(dot(d1, p) * 0.21 + time * 1.4);
    g += d2 * 0.07 * cos(dot(d2, p) * 0.37 + time * 1.9);
    g += d3 * 0.05 * cos(dot(d3, p) * 0.63 + time * 2.5);
    g *= fade;
    let n = normalize(vec3<f32>(-g.x, -g.y, 1.0));
    let to_eye = -dir;
    let fresnel = 0.04 + 0.96 * pow(1.0 - max(dot(n, to_eye), 0.0), 5.0);
    let diffuse = max(dot(n, view.sun.xyz), 0.0);
    let base = mix(view.sea_deep.rgb, view.sea_light.rgb, 0.5 + 0.5 * (g.x + g.y) * 3.0);
    var c = base * (0.55 + 0.45 * diffuse);
    c = mix(c, view.sky_horizon.rgb, fresnel * 0.55);
    let h = normalize(view.sun.xyz + to_eye);
    c += vec3<f32>(pow(max(dot(n, h), 0.0), 180.0) * 0.5 * fade);

    // the metric grid: minor lines every `fog.w` metres, major lines every five
    let minor = grid_line(p, view.fog.w, 1.0);
    let major = grid_line(p, view.fog.w * 5.0, 1.6);
    c = mix(c, vec3<f32>(0.62, 0.72, 0.80), minor * 0.2);
    c = mix(c, vec3<f32>(0.80, 0.86, 0.92), major * 0.42);
    c = apply_fog(c, dist);

    let sky_t = clamp(dir.z * 2.5, 0.0, 1.0);
    let sky = mix(view.sky_horizon.rgb, view.sky_top.rgb, sqrt(sky_t));

    let is_sea = dir.z < -1e-5 && t < 1e6;
    let clip = view.clip_from_world * vec4<f32>(hit, 1.0);
    var out: SeaFrag;
    out.color = vec4<f32>(select(sky, c, is_sea), 1.0);
    out.depth = select(0.0, clamp(clip.z / clip.w, 0.0, 1.0), is_sea);
    return out;
}
