// Wide lines: each segment instance becomes a screen-space quad, `params.x` pixels wide (at 1080 rows), with square
// caps so consecutive segments join, and soft edges one pixel wide (anti-aliased without MSAA too). Dashes come from the path length carried by the segment's ends.

struct LineIn {
    @location(0) a: vec4<f32>,
    @location(1) b: vec4<f32>,
    @location(2) color: vec4<f32>,
    @location(3) params: vec4<f32>,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) dist: f32,
    @location(2) @interpolate(flat) dash: vec2<f32>,
    // signed distance from the centre line across the quad (pixels), and the half width: edge anti-aliasing
    @location(3) @interpolate(linear) across: f32,
    @location(4) @interpolate(flat) half_width: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: LineIn) -> LineOut {
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let e = ends[vi];
    let s = sides[vi];
    var c0 = view.clip_from_world * vec4<f32>(inst.a.xyz, 1.0);
    var c1 = view.clip_from_world * vec4<f32>(inst.b.xyz, 1.0);
    var d0 = inst.a.w;
    var d1 = inst.b.w;
    var out: LineOut;
    let eps = 0.05;
    if (c0.w < eps && c1.w < eps) {
        out.clip = vec4<f32>(0.0, 0.0, -2.0, 1.0);
        out.color = vec4<f32>(0.0);
        out.dist = 0.0;
        out.dash = vec2<f32>(0.0, 1.0);
        out.across = 0.0;
        out.half_width = 0.0;
        return out;
    }
    if (c0.w < eps) {
        let f = (eps - c0.w) / (c1.w - c0.w);
        c0 = mix(c0, c1, f);
        d0 = mix(d0, d1, f);
    }
    if (c1.w < eps) {
        let f = (eps - c1.w) / (c0.w - c1.w);
        c1 = mix(c1, c0, f);
        d1 = mix(d1, d0, f);
    }
    let half = view.viewport.xy * 0.5;
    let s0 = c0.xy / c0.w * half;
    let s1 = c1.xy / c1.w * half;
    let delta = s1 - s0;
    let len = length(delta);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-4) {
        dir = delta / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let hw = inst.params.x * view.viewport.z * 0.5;
    // one pixel wider than asked, for the soft edge
    let w = hw + 1.0;
    var c = c0;
    var d = d0;
    if (e > 0.5) {
        c = c1;
        d = d1;
    }
    let off = (nrm * s * w + dir * (e * 2.0 - 1.0) * w) / half;
    out.clip = vec4<f32>(c.xy + off * c.w, c.z, c.w);
    out.color = inst.color;
    out.dist = d;
    out.dash = vec2<f32>(inst.params.y * view.viewport.w, inst.params.z);
    out.across = s * w;
    out.half_width = hw;
    return out;
}

@fragment
fn fs_main(in: LineOut) -> @location(0) vec4<f32> {
    if (in.dash.x > 0.0 && fract(in.dist / in.dash.x) > in.dash.y) {
        discard;
    }
    let coverage = clamp(in.half_width + 0.5 - abs(in.across), 0.0, 1.0);
    return vec4<f32>(in.color.rgb, in.color.a * coverage);
}
