//! The renderer: pipelines for the sea and sky, lit triangles, wide lines and the 2D overlay, drawing a
//! [`SceneSnapshot`] into any `wgpu::TextureView` (an offscreen texture or a window's surface) with 4× MSAA and a
//! reversed depth buffer.

use super::camera::{Camera, CameraKind};
use super::mesh::{
    LineInstance, Lines, MeshVertex, OverlayVertex, Rgba, Triangles, star_points, z_to,
};
use super::scene::{Scene, SceneSnapshot, UavShape};
use super::text::{TextAtlas, TextSize};
use crate::ship::ShipPartKind;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4Swizzles};
use std::ops::Range;

/// The colours of the picture (sRGB), as in the paper's figure where it has them.
pub mod palette {
    use super::Rgba;
    /// The actual path: solid green.
    pub const ACTUAL: Rgba = Rgba::rgb(20, 170, 60);
    /// The nominal path: dashed grey.
    pub const NOMINAL: Rgba = Rgba::rgb(128, 128, 128);
    /// The ITP segment of the nominal path.
    pub const ITP: Rgba = Rgba::rgb(240, 140, 0);
    /// The glide slope's curtain (translucent).
    pub const GLIDE: Rgba = Rgba(70, 130, 220, 0.22);
    /// The start point.
    pub const START: Rgba = Rgba::rgb(30, 80, 220);
    /// Gust markers and arrows.
    pub const GUST: Rgba = Rgba::rgb(160, 40, 200);
    /// The target on the deck: a red star.
    pub const TARGET: Rgba = Rgba::rgb(230, 20, 20);
    /// The UAV's body.
    pub const UAV: Rgba = Rgba::rgb(245, 160, 20);
    /// Axes and ticks.
    pub const AXIS: Rgba = Rgba::rgb(35, 40, 50);
    /// Text.
    pub const TEXT: Rgba = Rgba::rgb(20, 22, 28);
}

/// How one picture is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawOptions {
    /// The camera.
    pub camera: CameraKind,
    /// With the overview camera, an inset of the deck in the top right corner.
    pub inset: bool,
    /// Title, legend, axis and marker labels.
    pub labels: bool,
    /// A camera placed by the caller (the desktop app's orbit camera) instead of `camera`'s. A camera with a
    /// display scale other than one is drawn as the overview is (markers of a fixed size, axes, drop lines).
    pub camera_override: Option<Camera>,
    /// What is drawn.
    pub layers: Layers,
    /// The camera's name in the subtitle, where the caller placed it (`camera_override`); else `camera`'s name.
    pub camera_name: Option<&'static str>,
}

impl DrawOptions {
    /// The default picture of a camera: labels on, the deck inset with the overview, every layer.
    pub fn new(camera: CameraKind) -> DrawOptions {
        DrawOptions {
            camera,
            inset: camera == CameraKind::Overview,
            labels: true,
            camera_override: None,
            layers: Layers::ALL,
            camera_name: None,
        }
    }
}

/// The parts of the picture that can be hidden (labels are [`DrawOptions::labels`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Layers {
    /// The nominal (reference) path and its ITP segment.
    pub nominal: bool,
    /// The actual path flown so far.
    pub actual: bool,
    /// The glide slope's translucent curtain.
    pub glide_slope: bool,
    /// Gust markers and arrows.
    pub gusts: bool,
    /// The ship.
    pub ship: bool,
    /// The metric grid on the sea.
    pub sea_grid: bool,
}

impl Layers {
    /// Everything drawn (the headless pictures).
    pub const ALL: Layers = Layers {
        nominal: true,
        actual: true,
        glide_slope: true,
        gusts: true,
        ship: true,
        sea_grid: true,
    };
}

impl Default for Layers {
    fn default() -> Self {
        Layers::ALL
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ViewUniform {
    clip_from_world: [[f32; 4]; 4],
    world_from_clip: [[f32; 4]; 4],
    eye: [f32; 4],
    viewport: [f32; 4],
    sun: [f32; 4],
    fog: [f32; 4],
    sky_top: [f32; 4],
    sky_horizon: [f32; 4],
    sea_deep: [f32; 4],
    sea_light: [f32; 4],
}

const VIEW_SLOTS: usize = 2;
const VIEW_STRIDE: u64 = 256;

/// A GPU buffer that grows (to the next power of two) when the data outgrows it, and is otherwise reused.
struct GrowBuffer {
    buf: wgpu::Buffer,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> GrowBuffer {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        GrowBuffer {
            buf: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            }),
            usage,
            label,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[u8]) {
        let need = (data.len() as u64).max(4);
        if need > self.buf.size() {
            self.buf = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: need.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            });
        }
        if !data.is_empty() {
            queue.write_buffer(&self.buf, 0, data);
        }
    }
}

struct Targets {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// What one viewport draws: its camera and its ranges in the shared buffers.
struct ViewDraw {
    rect: [f32; 4],
    tris_opaque: Range<u32>,
    tris_alpha: Range<u32>,
    lines: Range<u32>,
}

/// Draws scenes into texture views of one colour format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    samples: u32,
    view_buf: wgpu::Buffer,
    view_bgs: Vec<wgpu::BindGroup>,
    sky_pipe: wgpu::RenderPipeline,
    sea_pipe: wgpu::RenderPipeline,
    mesh_pipe: wgpu::RenderPipeline,
    mesh_alpha_pipe: wgpu::RenderPipeline,
    line_pipe: wgpu::RenderPipeline,
    overlay_pipe: wgpu::RenderPipeline,
    overlay_layout: wgpu::BindGroupLayout,
    overlay_uniform: wgpu::Buffer,
    overlay_bg: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    atlas: TextAtlas,
    mesh_buf: GrowBuffer,
    line_buf: GrowBuffer,
    overlay_buf: GrowBuffer,
    tris: Triangles,
    lines: Lines,
    overlay: Vec<OverlayVertex>,
    targets: Option<Targets>,
    scratch: Vec<Vec3>,
}

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn shader(device: &wgpu::Device, label: &str, src: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    })
}

impl Renderer {
    /// A renderer for targets of `format` (an sRGB format such as `Rgba8UnormSrgb` gives the intended colours).
    /// With `msaa`, 4× MSAA where the adapter supports it for that format (on lavapipe it triples the cost of a
    /// frame; lines have soft edges either way).
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        msaa: bool,
    ) -> Renderer {
        let msaa_ok = adapter
            .get_texture_format_features(format)
            .flags
            .sample_count_supported(4)
            && adapter
                .get_texture_format_features(DEPTH_FORMAT)
                .flags
                .sample_count_supported(4);
        let samples = if msaa && msaa_ok { 4 } else { 1 };

        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let view_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("views"),
            size: VIEW_STRIDE * VIEW_SLOTS as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let view_bgs = (0..VIEW_SLOTS)
            .map(|i| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("view"),
                    layout: &view_layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &view_buf,
                            offset: i as u64 * VIEW_STRIDE,
                            size: wgpu::BufferSize::new(std::mem::size_of::<ViewUniform>() as u64),
                        }),
                    }],
                })
            })
            .collect();
        let common = include_str!("../../shaders/common.wgsl");
        let sea_sm = shader(
            device,
            "sea",
            &format!("{common}\n{}", include_str!("../../shaders/sea.wgsl")),
        );
        let mesh_sm = shader(
            device,
            "mesh",
            &format!("{common}\n{}", include_str!("../../shaders/mesh.wgsl")),
        );
        let line_sm = shader(
            device,
            "line",
            &format!("{common}\n{}", include_str!("../../shaders/line.wgsl")),
        );
        let overlay_sm = shader(
            device,
            "overlay",
            include_str!("../../shaders/overlay.wgsl"),
        );
        let layout3d = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("3d"),
            bind_group_layouts: &[Some(&view_layout)],
            immediate_size: 0,
        });
        let overlay_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let overlay_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay"),
            bind_group_layouts: &[Some(&overlay_layout)],
            immediate_size: 0,
        });
        let ms = wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let depth = |write: bool, compare: wgpu::CompareFunction| {
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            })
        };
        let target = |blend: Option<wgpu::BlendState>| {
            [Some(wgpu::ColorTargetState {
                format,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })]
        };
        let opaque_t = target(None);
        let alpha_t = target(Some(wgpu::BlendState::ALPHA_BLENDING));
        let prim = wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        };
        let mesh_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let mesh_vbl = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &mesh_attrs,
        })];
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4];
        let line_vbl = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &line_attrs,
        })];
        let overlay_attrs =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4];
        let overlay_vbl = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<OverlayVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &overlay_attrs,
        })];
        let pipeline = |label: &str,
                        layout: &wgpu::PipelineLayout,
                        module: &wgpu::ShaderModule,
                        buffers: &[Option<wgpu::VertexBufferLayout>],
                        targets: &[Option<wgpu::ColorTargetState>],
                        depth_stencil: Option<wgpu::DepthStencilState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: prim,
                depth_stencil,
                multisample: ms,
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        use wgpu::CompareFunction as C;
        let sky_pipe = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("sky"),
            layout: Some(&layout3d),
            vertex: wgpu::VertexState {
                module: &sea_sm,
                entry_point: Some("vs_sky"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: prim,
            depth_stencil: depth(true, C::Always),
            multisample: ms,
            fragment: Some(wgpu::FragmentState {
                module: &sea_sm,
                entry_point: Some("fs_sky"),
                compilation_options: Default::default(),
                targets: &opaque_t,
            }),
            multiview_mask: None,
            cache: None,
        });
        let sea_pipe = pipeline(
            "sea",
            &layout3d,
            &sea_sm,
            &[],
            &opaque_t,
            depth(true, C::GreaterEqual),
        );
        let mesh_pipe = pipeline(
            "mesh",
            &layout3d,
            &mesh_sm,
            &mesh_vbl,
            &opaque_t,
            depth(true, C::GreaterEqual),
        );
        let mesh_alpha_pipe = pipeline(
            "mesh-alpha",
            &layout3d,
            &mesh_sm,
            &mesh_vbl,
            &alpha_t,
            depth(false, C::GreaterEqual),
        );
        let line_pipe = pipeline(
            "line",
            &layout3d,
            &line_sm,
            &line_vbl,
            &alpha_t,
            depth(false, C::GreaterEqual),
        );
        let overlay_pipe = pipeline(
            "overlay",
            &overlay_pl,
            &overlay_sm,
            &overlay_vbl,
            &alpha_t,
            depth(false, C::Always),
        );

        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("atlas"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let overlay_uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("screen"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let atlas = TextAtlas::new(1.0);
        let overlay_bg = Self::atlas_bind_group(
            device,
            queue,
            &overlay_layout,
            &overlay_uniform,
            &sampler,
            &atlas,
        );
        let v = wgpu::BufferUsages::VERTEX;
        Renderer {
            format,
            samples,
            view_buf,
            view_bgs,
            sky_pipe,
            sea_pipe,
            mesh_pipe,
            mesh_alpha_pipe,
            line_pipe,
            overlay_pipe,
            overlay_layout,
            overlay_uniform,
            overlay_bg,
            sampler,
            atlas,
            mesh_buf: GrowBuffer::new(device, "triangles", v, 1 << 20),
            line_buf: GrowBuffer::new(device, "lines", v, 1 << 18),
            overlay_buf: GrowBuffer::new(device, "overlay", v, 1 << 18),
            tris: Triangles::default(),
            lines: Lines::default(),
            overlay: Vec::new(),
            targets: None,
            scratch: Vec::new(),
        }
    }

    fn atlas_bind_group(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        uniform: &wgpu::Buffer,
        sampler: &wgpu::Sampler,
        atlas: &TextAtlas,
    ) -> wgpu::BindGroup {
        let size = wgpu::Extent3d {
            width: atlas.width,
            height: atlas.height,
            depth_or_array_layers: 1,
        };
        let tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("glyphs"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &tex,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &atlas.pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(atlas.width),
                rows_per_image: Some(atlas.height),
            },
            size,
        );
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        })
    }

    /// The colour format this renderer draws.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples per pixel (4, or 1 where the adapter cannot).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let make = |format, label| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let msaa = (self.samples > 1).then(|| make(self.format, "msaa"));
        let depth = make(DEPTH_FORMAT, "depth");
        self.targets = Some(Targets { size, msaa, depth });
        let scale = size.1 as f32 / 1080.0;
        if (scale - self.atlas.scale).abs() > 0.02 {
            self.atlas = TextAtlas::new(scale);
            self.overlay_bg = Self::atlas_bind_group(
                device,
                queue,
                &self.overlay_layout,
                &self.overlay_uniform,
                &self.sampler,
                &self.atlas,
            );
        }
    }

    /// Records the drawing of `snap` into `encoder`, into `target` (a view of a texture `size` pixels, of this
    /// renderer's format). Buffers are written through `queue` before the encoder is submitted.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        scene: &Scene,
        snap: &SceneSnapshot,
        opts: &DrawOptions,
    ) {
        let size = (size.0.max(1), size.1.max(1));
        self.ensure_targets(device, queue, size);
        let (w, h) = (size.0 as f32, size.1 as f32);
        let px_scale = h / 1080.0;

        // viewports: the main picture, and the deck inset in the top right corner
        let mut views: Vec<(Camera, [f32; 4], bool)> = Vec::with_capacity(2);
        let main_cam = opts
            .camera_override
            .unwrap_or_else(|| Camera::of(opts.camera, scene, snap, w / h));
        views.push((
            main_cam,
            [0.0, 0.0, w, h],
            main_cam.exaggeration != Vec3::ONE,
        ));
        if opts.inset && opts.camera == CameraKind::Overview {
            let iw = (w * 0.30).round();
            let ih = (iw * 0.62).round();
            let m = (14.0 * px_scale).round();
            let rect = [w - iw - m, m + (52.0 * px_scale).round(), iw, ih];
            let cam = Camera::of(CameraKind::Deck, scene, snap, iw / ih);
            views.push((cam, rect, false));
        }

        self.tris.clear();
        self.lines.clear();
        self.overlay.clear();
        let mut draws = Vec::with_capacity(2);
        let mut uniforms = [ViewUniform::zeroed(); VIEW_SLOTS];
        for (vi, (cam, rect, overview)) in views.iter().enumerate() {
            let vh = rect[3];
            let t0 = self.tris.verts.len() as u32;
            if opts.layers.ship {
                build_ship(&mut self.tris, scene, snap, cam.unscale());
            }
            build_view_meshes(
                &mut self.tris,
                scene,
                snap,
                cam,
                vh,
                *overview,
                &opts.layers,
            );
            let t1 = self.tris.verts.len() as u32;
            if opts.layers.glide_slope {
                build_glide_curtain(&mut self.tris, scene, &mut self.scratch);
            }
            let t2 = self.tris.verts.len() as u32;
            let l0 = self.lines.segs.len() as u32;
            build_lines(
                &mut self.lines,
                scene,
                snap,
                cam,
                vh,
                *overview,
                &opts.layers,
                &mut self.scratch,
            );
            let l1 = self.lines.segs.len() as u32;
            draws.push(ViewDraw {
                rect: *rect,
                tris_opaque: t0..t1,
                tris_alpha: t1..t2,
                lines: l0..l1,
            });
            uniforms[vi] = view_uniform(cam, scene, snap, *rect, px_scale);
            if !opts.layers.sea_grid {
                uniforms[vi].fog[3] = 0.0;
            }
        }
        if opts.labels {
            self.build_overlay(scene, snap, &views, size, opts);
        }

        let mut bytes = [0u8; VIEW_STRIDE as usize * VIEW_SLOTS];
        for (i, u) in uniforms.iter().enumerate() {
            let b = bytemuck::bytes_of(u);
            bytes[i * VIEW_STRIDE as usize..i * VIEW_STRIDE as usize + b.len()].copy_from_slice(b);
        }
        queue.write_buffer(&self.view_buf, 0, &bytes);
        queue.write_buffer(
            &self.overlay_uniform,
            0,
            bytemuck::cast_slice(&[w, h, 0.0, 0.0]),
        );
        self.mesh_buf
            .write(device, queue, bytemuck::cast_slice(&self.tris.verts));
        self.line_buf
            .write(device, queue, bytemuck::cast_slice(&self.lines.segs));
        self.overlay_buf
            .write(device, queue, bytemuck::cast_slice(&self.overlay));

        let targets = self.targets.as_ref().expect("made above");
        let (view, resolve) = match &targets.msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(sky_clear()),
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        for (i, d) in draws.iter().enumerate() {
            let [x, y, vw, vh] = d.rect;
            pass.set_viewport(x, y, vw, vh, 0.0, 1.0);
            pass.set_scissor_rect(x as u32, y as u32, vw as u32, vh as u32);
            pass.set_bind_group(0, &self.view_bgs[i], &[]);
            // the main view starts from the clear (the sky's horizon colour); an inset resets its depth with the sky
            if i > 0 {
                pass.set_pipeline(&self.sky_pipe);
                pass.draw(0..3, 0..1);
            }
            pass.set_pipeline(&self.mesh_pipe);
            pass.set_vertex_buffer(0, self.mesh_buf.buf.slice(..));
            if !d.tris_opaque.is_empty() {
                pass.draw(d.tris_opaque.clone(), 0..1);
            }
            // the sea after the opaque meshes: the hull hides what it covers, and the depth test skips it
            pass.set_pipeline(&self.sea_pipe);
            pass.draw(0..6, 0..1);
            if !d.tris_alpha.is_empty() {
                pass.set_pipeline(&self.mesh_alpha_pipe);
                pass.draw(d.tris_alpha.clone(), 0..1);
            }
            if !d.lines.is_empty() {
                pass.set_pipeline(&self.line_pipe);
                pass.set_vertex_buffer(0, self.line_buf.buf.slice(..));
                pass.draw(0..6, d.lines.clone());
            }
        }
        if !self.overlay.is_empty() {
            pass.set_viewport(0.0, 0.0, w, h, 0.0, 1.0);
            pass.set_scissor_rect(0, 0, size.0, size.1);
            pass.set_pipeline(&self.overlay_pipe);
            pass.set_bind_group(0, &self.overlay_bg, &[]);
            pass.set_vertex_buffer(0, self.overlay_buf.buf.slice(..));
            pass.draw(0..self.overlay.len() as u32, 0..1);
        }
    }

    fn build_overlay(
        &mut self,
        scene: &Scene,
        snap: &SceneSnapshot,
        views: &[(Camera, [f32; 4], bool)],
        size: (u32, u32),
        opts: &DrawOptions,
    ) {
        let (w, h) = (size.0 as f32, size.1 as f32);
        let s = h / 1080.0;
        let mut o = Overlay {
            out: &mut self.overlay,
            atlas: &self.atlas,
            white: self.atlas.white_uv(),
        };
        let (main_cam, rect, overview) = views[0];
        let m = main_cam.clip_from_world(rect[2] / rect[3]);
        let project = |p: Vec3| -> Option<Vec2> {
            let c = m * p.extend(1.0);
            if c.w <= 0.0 {
                return None;
            }
            let n = c.xy() / c.w;
            let q = Vec2::new(
                (n.x + 1.0) * 0.5 * rect[2] + rect[0],
                (1.0 - n.y) * 0.5 * rect[3] + rect[1],
            );
            (q.x > -50.0 && q.x < w + 50.0 && q.y > -50.0 && q.y < h + 50.0).then_some(q)
        };
        let text_c = palette::TEXT.linear();
        if overview {
            // axes: tick labels and titles
            let ax = Axes::of(scene);
            for (p, label, dir) in ax.ticks() {
                if let Some(q) = project(p) {
                    let tw = o.atlas.width_of(&label, TextSize::Tick);
                    let lh = o.atlas.line_height(TextSize::Tick);
                    let pos = q + dir * 16.0 * s
                        - Vec2::new(tw * (0.5 - 0.5 * dir.x), lh * (0.5 - 0.5 * dir.y));
                    o.text(&label, pos, TextSize::Tick, text_c);
                }
            }
            for (p, label, dir) in ax.titles() {
                if let Some(q) = project(p) {
                    let tw = o.atlas.width_of(label, TextSize::Label);
                    let lh = o.atlas.line_height(TextSize::Label);
                    let pos = q + dir * 44.0 * s - Vec2::new(tw * 0.5, lh * 0.5);
                    o.text(label, pos, TextSize::Label, text_c);
                }
            }
            // the target, as a red star that stays visible at this scale
            if let Some(q) = project(snap.target_m) {
                o.star(q, 14.0 * s, Rgba::rgb(255, 255, 255).linear());
                o.star(q, 11.0 * s, palette::TARGET.linear());
            }
        }
        // marker labels
        let label = |o: &mut Overlay, p: Vec3, text: &str, off: Vec2| {
            if let Some(q) = project(p) {
                let pos = q + off * s;
                o.boxed_text(text, pos, TextSize::Label, text_c, s);
            }
        };
        let start = scene.start_m;
        label(
            &mut o,
            start,
            &format!(
                "Start point ({:.0}, {:.0}, {:.0}) m",
                start.x, start.y, start.z
            ),
            Vec2::new(16.0, -44.0),
        );
        for g in &scene.gusts {
            if opts.layers.gusts && g.onset_s <= scene.end_s {
                let text = format!(
                    "{} (t = {:.0} s, {:.1} m/s)",
                    g.name,
                    g.onset_s,
                    g.peak_mps.length()
                );
                label(&mut o, g.position_m, &text, Vec2::new(14.0, 14.0));
            }
        }
        if let Some((t, p)) = scene.touchdown
            && snap.t_s >= t
        {
            label(
                &mut o,
                p,
                &format!("Touchdown t = {t:.2} s"),
                Vec2::new(-110.0, 30.0),
            );
        }
        if overview {
            if let Some(p) =
                point_at_time(scene, scene.glide_end_s * 0.72).filter(|_| opts.layers.glide_slope)
            {
                label(&mut o, p, "Glide slope", Vec2::new(-40.0, 40.0));
            }
            if let Some(p) =
                point_at_time(scene, (scene.glide_end_s + scene.nominal_touchdown_s) / 2.0)
                    .filter(|_| opts.layers.nominal)
            {
                label(&mut o, p, "ITP", Vec2::new(-20.0, -48.0));
            }
        }

        // the title
        let title = format!(
            "3D UAV trajectory: {} preset, {} controller, {}",
            scene.scenario_name, scene.controller, scene.outcome
        );
        let tw = o.atlas.width_of(&title, TextSize::Title);
        o.text(
            &title,
            Vec2::new((w - tw) / 2.0, 12.0 * s),
            TextSize::Title,
            text_c,
        );
        let sub = format!(
            "t = {:.2} s, camera: {}",
            snap.t_s,
            opts.camera_name.unwrap_or(opts.camera.name())
        );
        let sw = o.atlas.width_of(&sub, TextSize::Legend);
        o.text(
            &sub,
            Vec2::new((w - sw) / 2.0, 50.0 * s),
            TextSize::Legend,
            text_c,
        );

        // the inset's frame and caption
        if let Some((_, r, _)) = views.get(1) {
            let b = 3.0 * s;
            let frame = palette::AXIS.linear();
            o.rect(r[0] - b, r[1] - b, r[2] + 2.0 * b, b, frame);
            o.rect(r[0] - b, r[1] + r[3], r[2] + 2.0 * b, b, frame);
            o.rect(r[0] - b, r[1], b, r[3], frame);
            o.rect(r[0] + r[2], r[1], b, r[3], frame);
            let cap = format!("Flight deck at t = {:.2} s", snap.t_s);
            o.boxed_text(
                &cap,
                Vec2::new(r[0] + 8.0 * s, r[1] + r[3] - 38.0 * s),
                TextSize::Legend,
                text_c,
                s,
            );
        }

        // the legend, bottom left
        let entries: [(&str, u8); 7] = [
            ("Actual path", 0),
            ("Nominal path", 1),
            ("ITP segment", 2),
            ("Glide slope", 3),
            ("Start point", 4),
            ("Gust onset and direction", 5),
            ("Target on the deck", 6),
        ];
        let actual_label = format!("Actual path ({})", scene.controller);
        let lh = o.atlas.line_height(TextSize::Legend) * 1.25;
        let sample_w = 56.0 * s;
        let text_w = entries
            .iter()
            .map(|(t, k)| {
                o.atlas
                    .width_of(if *k == 0 { &actual_label } else { t }, TextSize::Legend)
            })
            .fold(0.0, f32::max);
        let pad = 12.0 * s;
        let bw = pad * 3.0 + sample_w + text_w;
        let bh = pad * 2.0 + lh * entries.len() as f32;
        let (bx, by) = (w - bw - 18.0 * s, h - bh - 18.0 * s);
        o.rect(bx, by, bw, bh, Rgba(255, 255, 255, 0.88).linear());
        o.rect(bx, by, bw, 1.5 * s, palette::AXIS.linear());
        o.rect(bx, by + bh - 1.5 * s, bw, 1.5 * s, palette::AXIS.linear());
        o.rect(bx, by, 1.5 * s, bh, palette::AXIS.linear());
        o.rect(bx + bw - 1.5 * s, by, 1.5 * s, bh, palette::AXIS.linear());
        for (i, (t, k)) in entries.iter().enumerate() {
            let y = by + pad + lh * i as f32;
            let cy = y + lh * 0.45;
            let x0 = bx + pad;
            match k {
                0 => o.rect(
                    x0,
                    cy - 2.0 * s,
                    sample_w,
                    4.0 * s,
                    palette::ACTUAL.linear(),
                ),
                1 => {
                    let dash = sample_w / 3.5;
                    for j in 0..3 {
                        o.rect(
                            x0 + j as f32 * dash * 1.25,
                            cy - 3.0 * s,
                            dash * 0.75,
                            6.0 * s,
                            palette::NOMINAL.linear(),
                        );
                    }
                }
                2 => o.rect(x0, cy - 3.0 * s, sample_w, 6.0 * s, palette::ITP.linear()),
                3 => o.rect(
                    x0,
                    cy - 9.0 * s,
                    sample_w,
                    18.0 * s,
                    palette::GLIDE.with_alpha(0.45).linear(),
                ),
                4 => o.disc(
                    Vec2::new(x0 + sample_w / 2.0, cy),
                    7.0 * s,
                    palette::START.linear(),
                ),
                5 => {
                    o.disc(Vec2::new(x0 + 8.0 * s, cy), 6.0 * s, palette::GUST.linear());
                    o.rect(
                        x0 + 8.0 * s,
                        cy - 1.5 * s,
                        sample_w - 20.0 * s,
                        3.0 * s,
                        palette::GUST.linear(),
                    );
                    o.tri(
                        Vec2::new(x0 + sample_w, cy),
                        Vec2::new(x0 + sample_w - 13.0 * s, cy - 6.0 * s),
                        Vec2::new(x0 + sample_w - 13.0 * s, cy + 6.0 * s),
                        palette::GUST.linear(),
                    );
                }
                _ => o.star(
                    Vec2::new(x0 + sample_w / 2.0, cy),
                    10.0 * s,
                    palette::TARGET.linear(),
                ),
            }
            let label = if *k == 0 { actual_label.as_str() } else { t };
            o.text(
                label,
                Vec2::new(x0 + sample_w + pad, y),
                TextSize::Legend,
                text_c,
            );
        }
    }
}

/// Where the nominal path is at time `t`.
fn point_at_time(scene: &Scene, t: f64) -> Option<Vec3> {
    let i = scene.times_s.partition_point(|&x| x < t);
    scene.nominal_m.get(i).copied()
}

struct Overlay<'a> {
    out: &'a mut Vec<OverlayVertex>,
    atlas: &'a TextAtlas,
    white: [f32; 2],
}

impl Overlay<'_> {
    fn tri(&mut self, a: Vec2, b: Vec2, c: Vec2, color: [f32; 4]) {
        for p in [a, b, c] {
            self.out.push(OverlayVertex {
                pos: p.to_array(),
                uv: self.white,
                color,
            });
        }
    }
    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: [f32; 4]) {
        let (a, b, c, d) = (
            Vec2::new(x, y),
            Vec2::new(x + w, y),
            Vec2::new(x + w, y + h),
            Vec2::new(x, y + h),
        );
        self.tri(a, b, c, color);
        self.tri(a, c, d, color);
    }
    fn disc(&mut self, c: Vec2, r: f32, color: [f32; 4]) {
        let n = 20;
        for i in 0..n {
            let a0 = Vec2::from_angle(i as f32 / n as f32 * std::f32::consts::TAU) * r;
            let a1 = Vec2::from_angle((i + 1) as f32 / n as f32 * std::f32::consts::TAU) * r;
            self.tri(c, c + a0, c + a1, color);
        }
    }
    fn star(&mut self, c: Vec2, r: f32, color: [f32; 4]) {
        // screen y grows downwards: mirror so the star points up
        for (a, b) in star_points(Vec2::ZERO, r, 0.0) {
            self.tri(c, c + Vec2::new(a.x, -a.y), c + Vec2::new(b.x, -b.y), color);
        }
    }
    fn text(&mut self, text: &str, top_left: Vec2, size: TextSize, color: [f32; 4]) {
        self.atlas.layout(self.out, text, top_left, size, color);
    }
    fn boxed_text(&mut self, text: &str, top_left: Vec2, size: TextSize, color: [f32; 4], s: f32) {
        let tw = self.atlas.width_of(text, size);
        let lh = self.atlas.line_height(size);
        let p = 5.0 * s;
        self.rect(
            top_left.x - p,
            top_left.y - p * 0.6,
            tw + 2.0 * p,
            lh + p * 1.2,
            Rgba(255, 255, 255, 0.8).linear(),
        );
        self.text(text, top_left, size, color);
    }
}

/// The sky's colour at the horizon, as the clear colour (linear).
fn sky_clear() -> wgpu::Color {
    let c = SKY_HORIZON.linear();
    wgpu::Color {
        r: c[0] as f64,
        g: c[1] as f64,
        b: c[2] as f64,
        a: 1.0,
    }
}

const SKY_HORIZON: Rgba = Rgba::rgb(200, 216, 232);

fn view_uniform(
    cam: &Camera,
    scene: &Scene,
    snap: &SceneSnapshot,
    rect: [f32; 4],
    px_scale: f32,
) -> ViewUniform {
    let m = cam.clip_from_world(rect[2] / rect[3]);
    let dist = (cam.target_m - cam.eye_m).length();
    let sun = Vec3::new(0.35, -0.55, 0.76).normalize();
    // dashes scale with the distance to what is looked at, so they read the same in every camera
    let dash_scale = (dist / 2000.0).max(0.004);
    let grid = if dist > 600.0 { 50.0 } else { 10.0 };
    ViewUniform {
        clip_from_world: m.to_cols_array_2d(),
        world_from_clip: m.inverse().to_cols_array_2d(),
        eye: cam.eye_world_m().extend(scene.sea_level_m).to_array(),
        viewport: [rect[2], rect[3], px_scale.max(0.25), dash_scale],
        sun: sun.extend(0.42).to_array(),
        fog: [
            dist * 1.6 + 500.0,
            dist * 6.0 + 4000.0,
            snap.t_s as f32,
            grid,
        ],
        sky_top: Rgba::rgb(110, 160, 215).linear(),
        sky_horizon: SKY_HORIZON.linear(),
        sea_deep: Rgba::rgb(24, 66, 104).linear(),
        sea_light: Rgba::rgb(44, 100, 140).linear(),
    }
}

/// `world_from_ship`, with the display scale undone about the ship's origin (true proportions in every view).
fn ship_matrix(snap: &SceneSnapshot, unscale: Vec3) -> Mat4 {
    Mat4::from_translation(snap.ship_origin_m)
        * Mat4::from_scale(unscale)
        * Mat4::from_quat(snap.world_from_ship)
}

/// The ship at its pose: hull with a pointed bow, flight deck with its markings and the red star, hangar,
/// superstructure and mast.
fn build_ship(t: &mut Triangles, scene: &Scene, snap: &SceneSnapshot, unscale: Vec3) {
    let m = ship_matrix(snap, unscale);
    let g = &scene.ship;
    let l = g.length_m as f32;
    let hb = (g.beam_m / 2.0) as f32;
    let f = g.freeboard_m as f32;
    let stern = -l / 2.0;
    let bow = l / 2.0;
    let taper = bow - 0.22 * l;
    let hull_c = Rgba::rgb(92, 100, 110).linear();
    let deck_c = Rgba::rgb(66, 70, 76).linear();
    let fore_c = Rgba::rgb(118, 122, 128).linear();
    let plate = crate::ship::DECK_PLATE_M as f32;
    let mut draft = 4.0f32;
    let mut deck_end = stern + g.deck_length_m as f32;
    for p in &g.parts {
        let c = p.center_m.as_vec3();
        let he = p.half_extents_m.as_vec3();
        match p.kind {
            ShipPartKind::Hull => draft = he.z * 2.0 - f + plate,
            ShipPartKind::FlightDeck => deck_end = c.x + he.x,
            ShipPartKind::Hangar => {
                let mm = m * Mat4::from_translation(c);
                t.cuboid(&mm, he, Rgba::rgb(186, 190, 196).linear());
                // the hangar door, facing the deck
                let door = m
                    * Mat4::from_translation(Vec3::new(c.x - he.x - 0.02, c.y, c.z - he.z * 0.2))
                    * Mat4::from_rotation_y(-std::f32::consts::FRAC_PI_2);
                t.flat_rect(
                    &door,
                    -he.z * 0.75,
                    he.z * 0.75,
                    -he.y * 0.7,
                    he.y * 0.7,
                    Rgba::rgb(120, 126, 134).linear(),
                );
            }
            ShipPartKind::Superstructure => {
                let mm = m * Mat4::from_translation(c);
                t.cuboid(&mm, he, Rgba::rgb(206, 209, 214).linear());
                // bridge windows, a mast and a funnel
                let win = m
                    * Mat4::from_translation(Vec3::new(c.x + he.x + 0.02, c.y, c.z + he.z * 0.6))
                    * Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
                t.flat_rect(
                    &win,
                    -0.8,
                    0.8,
                    -he.y * 0.8,
                    he.y * 0.8,
                    Rgba::rgb(40, 50, 64).linear(),
                );
                let mast =
                    m * Mat4::from_translation(Vec3::new(c.x + he.x * 0.3, c.y, c.z + he.z + 5.0));
                t.cuboid(
                    &mast,
                    Vec3::new(0.4, 0.4, 5.0),
                    Rgba::rgb(80, 84, 90).linear(),
                );
                let yard =
                    m * Mat4::from_translation(Vec3::new(c.x + he.x * 0.3, c.y, c.z + he.z + 8.0));
                t.cuboid(
                    &yard,
                    Vec3::new(0.2, 3.0, 0.2),
                    Rgba::rgb(80, 84, 90).linear(),
                );
                let funnel =
                    m * Mat4::from_translation(Vec3::new(c.x - he.x * 0.45, c.y, c.z + he.z + 2.0));
                t.cuboid(
                    &funnel,
                    Vec3::new(2.5, 2.0, 2.0),
                    Rgba::rgb(60, 62, 66).linear(),
                );
            }
            _ => {}
        }
    }
    // hull: a convex plan outline with a pointed bow
    let hull = [
        Vec2::new(stern, -hb),
        Vec2::new(taper, -hb),
        Vec2::new(bow, 0.0),
        Vec2::new(taper, hb),
        Vec2::new(stern, hb),
    ];
    t.prism(&m, &hull, -draft, f - plate, hull_c, hull_c);
    let fore = [
        Vec2::new(deck_end, -hb),
        Vec2::new(taper, -hb),
        Vec2::new(bow, 0.0),
        Vec2::new(taper, hb),
        Vec2::new(deck_end, hb),
    ];
    t.prism(&m, &fore, f - plate, f, fore_c, fore_c);
    let deck = [
        Vec2::new(stern, -hb),
        Vec2::new(deck_end, -hb),
        Vec2::new(deck_end, hb),
        Vec2::new(stern, hb),
    ];
    t.prism(&m, &deck, f - plate, f, hull_c, deck_c);
    // waterline boot-topping stripe, so the hull reads against the sea
    let stripe = Rgba::rgb(150, 40, 36).linear();
    let wl = m * Mat4::from_translation(Vec3::new(0.0, 0.0, 0.0));
    let boot = [
        Vec2::new(stern - 0.03, -hb - 0.03),
        Vec2::new(taper, -hb - 0.03),
        Vec2::new(bow + 0.05, 0.0),
        Vec2::new(taper, hb + 0.03),
        Vec2::new(stern - 0.03, hb + 0.03),
    ];
    t.prism(&wl, &boot, -0.6, 0.5, stripe, stripe);

    // deck markings: edge lines, centreline, touchdown circle, the red star on the target
    let paint = m * Mat4::from_translation(Vec3::new(0.0, 0.0, f + 0.03));
    let white = Rgba::rgb(235, 235, 235).linear();
    let yellow = Rgba::rgb(235, 200, 40).linear();
    t.flat_rect(&paint, stern + 0.3, deck_end, -hb + 0.3, -hb + 0.6, white);
    t.flat_rect(&paint, stern + 0.3, deck_end, hb - 0.6, hb - 0.3, white);
    t.flat_rect(&paint, stern + 0.3, stern + 0.6, -hb + 0.3, hb - 0.3, white);
    t.flat_rect(&paint, stern + 0.6, deck_end, -0.12, 0.12, yellow);
    let tgt = g.target_ship_m.as_vec3();
    let ring = m * Mat4::from_translation(Vec3::new(tgt.x, tgt.y, f + 0.04));
    t.ring(&ring, 3.6, 3.9, 48, yellow);
    let star = m
        * Mat4::from_translation(Vec3::new(tgt.x, tgt.y, f + 0.05))
        * Mat4::from_rotation_z(-std::f32::consts::FRAC_PI_2);
    t.star(&star, 2.0, palette::TARGET.linear());
}

/// The UAV: fuselage, four arms with rotors, landing gear. `scale` enlarges it about its feet (for far cameras).
fn build_uav(
    t: &mut Triangles,
    scene: &Scene,
    pos: Vec3,
    q: Quat,
    scale: f32,
    unscale: Vec3,
    rotor_speed_frac: &[f32],
) {
    let u = &scene.uav;
    let lift = q * Vec3::Z * (u.gear_height_m * (scale - 1.0));
    let m = Mat4::from_translation(pos)
        * Mat4::from_scale(unscale)
        * Mat4::from_scale_rotation_translation(Vec3::splat(scale), q, lift);
    let he = u.body_half_extents_m;
    let body_c = palette::UAV.linear();
    let dark = Rgba::rgb(45, 46, 52).linear();
    t.cuboid(&m, Vec3::new(he.x * 0.55, he.y * 0.35, he.z), body_c);
    let canopy = m * Mat4::from_translation(Vec3::new(he.x * 0.2, 0.0, he.z));
    t.cuboid(
        &canopy,
        Vec3::new(he.x * 0.25, he.y * 0.2, he.z * 0.5),
        dark,
    );
    let arm_len = (he.x * he.x + he.y * he.y).sqrt();
    if u.rotor_count > 0 {
        build_rotors(t, &m, u, rotor_speed_frac, dark);
    }
    let generic_arms: &[(f32, f32)] = if u.rotor_count > 0 {
        &[]
    } else {
        &[(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
    };
    for &(sx, sy) in generic_arms {
        let dir = Vec3::new(sx * he.x, sy * he.y, 0.0) / arm_len;
        let yaw = dir.y.atan2(dir.x);
        let arm = m
            * Mat4::from_translation(dir * arm_len * 0.5 + Vec3::Z * he.z * 0.5)
            * Mat4::from_rotation_z(yaw);
        t.cuboid(&arm, Vec3::new(arm_len * 0.5, 0.05, 0.04), dark);
        let hub = m * Mat4::from_translation(dir * arm_len + Vec3::Z * he.z * 0.5);
        t.cylinder(&hub, 0.08, 0.16, 8, dark);
        let rotor = m * Mat4::from_translation(dir * arm_len + Vec3::Z * (he.z * 0.5 + 0.16));
        t.cylinder(
            &rotor,
            arm_len * 0.42,
            0.02,
            20,
            Rgba::rgb(70, 72, 80).linear(),
        );
    }
    // gear: two skids on struts
    let foot_z = -u.gear_height_m;
    for sy in [-1.0f32, 1.0] {
        let y = sy * u.gear_track_m / 2.0;
        let skid = m * Mat4::from_translation(Vec3::new(0.0, y, foot_z + 0.03));
        t.cuboid(
            &skid,
            Vec3::new(u.gear_wheelbase_m * 0.65, 0.035, 0.03),
            dark,
        );
        for sx in [-1.0f32, 1.0] {
            let x = sx * u.gear_wheelbase_m / 2.0 * 0.7;
            let top = Vec3::new(x * 0.6, y * 0.45, -he.z);
            let bottom = Vec3::new(x, y, foot_z + 0.03);
            let mid = (top + bottom) / 2.0;
            let d = bottom - top;
            let strut = m * Mat4::from_rotation_translation(z_to(d), mid);
            t.cuboid(&strut, Vec3::new(0.03, 0.03, d.length() / 2.0), dark);
        }
    }
}

/// A multirotor's arms, hubs and rotor discs at their real positions and radius; each disc's colour goes from grey at
/// idle to orange at top speed, so the discs show what the mixer asks of each rotor.
fn build_rotors(t: &mut Triangles, m: &Mat4, u: &UavShape, speed_frac: &[f32], dark: [f32; 4]) {
    let idle = Vec3::new(0.30, 0.31, 0.34);
    let top = Vec3::new(0.95, 0.45, 0.05);
    for (k, hub_pos) in u.rotors_m[..u.rotor_count].iter().enumerate() {
        let r = Vec3::new(hub_pos.x, hub_pos.y, 0.0);
        let len = r.length();
        if len > 1e-3 {
            let arm = *m * Mat4::from_translation(r * 0.5) * Mat4::from_rotation_z(r.y.atan2(r.x));
            t.cuboid(&arm, Vec3::new(len * 0.5, 0.04, 0.03), dark);
        }
        let hub = *m * Mat4::from_translation(*hub_pos - Vec3::Z * 0.03);
        t.cylinder(&hub, 0.06, 0.06, 8, dark);
        let f = speed_frac.get(k).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        let c = idle.lerp(top, f);
        let disc = *m * Mat4::from_translation(*hub_pos + Vec3::Z * 0.03);
        t.cylinder(
            &disc,
            u.rotor_radius_m,
            0.01,
            24,
            Rgba::rgb(
                (c.x * 255.0) as u8,
                (c.y * 255.0) as u8,
                (c.z * 255.0) as u8,
            )
            .linear(),
        );
    }
}

/// What depends on the view: the UAV (enlarged when far), markers kept a fixed size on screen, gust arrows' heads.
fn build_view_meshes(
    t: &mut Triangles,
    scene: &Scene,
    snap: &SceneSnapshot,
    cam: &Camera,
    vh: f32,
    overview: bool,
    layers: &Layers,
) {
    let span = 2.0
        * (scene
            .uav
            .body_half_extents_m
            .x
            .max(scene.uav.body_half_extents_m.y));
    let mpp_uav = cam.metres_per_pixel(snap.uav_position_m, vh);
    let min_px = if overview { 16.0 } else { 0.0 };
    let scale = (min_px * mpp_uav / span).max(1.0);
    let inv = cam.unscale();
    build_uav(
        t,
        scene,
        snap.uav_position_m,
        snap.world_from_uav,
        scale,
        inv,
        &snap.rotor_speed_frac[..scene.uav.rotor_count],
    );

    let k = vh / 1080.0;
    let start_r = 9.0 * k * cam.metres_per_pixel(scene.start_m, vh);
    let from = t.verts.len();
    t.sphere(scene.start_m, start_r, palette::START.linear());
    t.unscale_from(from, scene.start_m, inv);
    for g in &scene.gusts {
        if !layers.gusts || g.onset_s > snap.t_s + 1e-9 {
            continue;
        }
        let mpp = cam.metres_per_pixel(g.position_m, vh);
        let first = t.verts.len();
        let a = g.position_m;
        t.sphere(a, 8.0 * k * mpp, palette::GUST.linear());
        // the head, built at true proportions about the marker, then squashed with it
        let dir = g.peak_mps.normalize_or(Vec3::X);
        let len = gust_arrow_len(g, mpp, k);
        let head = 26.0 * k * mpp;
        t.cone(
            a + dir * (len - head),
            a + dir * len,
            head * 0.45,
            16,
            palette::GUST.linear(),
            true,
        );
        t.unscale_from(first, a, inv);
    }
}

/// Length of a gust's arrow (display metres): 11 pixels (at 1080 rows) per m/s of peak gust, plus the marker.
fn gust_arrow_len(g: &super::scene::GustMarker, mpp: f32, k: f32) -> f32 {
    g.peak_mps.length() * 11.0 * k * mpp + 10.0 * k * mpp
}

/// The glide slope: a translucent curtain from the nominal glide path down to the sea.
fn build_glide_curtain(t: &mut Triangles, scene: &Scene, scratch: &mut Vec<Vec3>) {
    scratch.clear();
    let step = (scene.times_s.len() / 40).max(1);
    for (i, p) in scene.nominal_m.iter().enumerate() {
        if scene.phase[i] == 0 && i % step == 0 {
            scratch.push(*p);
        }
    }
    if let Some(i) = scene.phase.iter().position(|&ph| ph != 0) {
        scratch.push(scene.nominal_m[i]);
    }
    let sea = scene.sea_level_m;
    let c = palette::GLIDE.linear();
    for w in scratch.windows(2) {
        let (a, b) = (w[0], w[1]);
        t.quad(a.with_z(sea), b.with_z(sea), b, a, c, false);
    }
    // its edge on the sea, so the slope's foot reads
}

/// The paths (nominal dashed grey, ITP orange, actual green up to now), gust arrow shafts, drop lines and axes.
#[allow(clippy::too_many_arguments)]
fn build_lines(
    l: &mut Lines,
    scene: &Scene,
    snap: &SceneSnapshot,
    cam: &Camera,
    vh: f32,
    overview: bool,
    layers: &Layers,
    scratch: &mut Vec<Vec3>,
) {
    let k = vh / 1080.0;
    let w_scale = if overview { 1.0 } else { 0.8 };
    // nominal, decimated to 10 Hz for the overview (straight parts need few segments)
    let stride = if overview { 5 } else { 1 };
    scratch.clear();
    for (i, p) in scene.nominal_m.iter().enumerate() {
        if layers.nominal && (i % stride == 0 || i + 1 == scene.nominal_m.len()) {
            scratch.push(*p);
        }
    }
    l.polyline(
        scratch,
        palette::NOMINAL.linear(),
        9.0 * w_scale,
        24.0,
        0.55,
    );
    // ITP segment: the nominal path after the glide
    scratch.clear();
    for (i, p) in scene.nominal_m.iter().enumerate() {
        if layers.nominal
            && scene.phase[i] != 0
            && (i % stride == 0 || scene.phase.get(i + 1).is_none())
        {
            scratch.push(*p);
        }
    }
    if let Some(i) = scene.phase.iter().position(|&ph| ph != 0)
        && i > 0
        && layers.nominal
    {
        scratch.insert(0, scene.nominal_m[i - 1]);
    }
    l.polyline(scratch, palette::ITP.linear(), 6.0 * w_scale, 0.0, 1.0);
    // actual path up to now
    scratch.clear();
    let n = snap.trail_len.min(scene.actual_m.len());
    for (i, p) in scene.actual_m[..n].iter().enumerate() {
        if i % stride == 0 {
            scratch.push(*p);
        }
    }
    scratch.push(snap.uav_position_m);
    if !layers.actual {
        scratch.clear();
    }
    l.polyline(scratch, palette::ACTUAL.linear(), 3.6 * w_scale, 0.0, 1.0);

    // gust arrows and the drop lines of the markers to the sea
    let sea = scene.sea_level_m;
    for g in &scene.gusts {
        if !layers.gusts || g.onset_s > snap.t_s + 1e-9 {
            continue;
        }
        let mpp = cam.metres_per_pixel(g.position_m, vh);
        let inv = cam.unscale();
        let dir = g.peak_mps.normalize_or(Vec3::X);
        let len = gust_arrow_len(g, mpp, k);
        let a = g.position_m;
        l.seg(
            a + dir * 8.0 * k * mpp * inv,
            a + dir * (len - 18.0 * k * mpp) * inv,
            palette::GUST.linear(),
            5.0,
        );
        if overview {
            l.seg(
                g.position_m,
                g.position_m.with_z(sea),
                palette::GUST.with_alpha(0.6).linear(),
                1.5,
            );
        }
    }
    if overview {
        l.seg(
            scene.start_m,
            scene.start_m.with_z(sea),
            palette::START.with_alpha(0.7).linear(),
            1.5,
        );
        let ax = Axes::of(scene);
        ax.lines(l, cam, vh);
    }
}

/// The axes of the overview, as in a 3D plot: x along the front edge, y along the left edge (both on the sea),
/// z up the back left corner, ticks at round metres.
struct Axes {
    lo: Vec3,
    hi: Vec3,
    step: Vec3,
    z0: f32,
}

fn nice_step(range: f32, target_ticks: f32) -> f32 {
    let raw = range / target_ticks;
    let mag = 10f32.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 2.25 {
        2.0
    } else if f < 3.5 {
        2.5
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

impl Axes {
    fn of(scene: &Scene) -> Axes {
        let (lo, hi) = scene.bounds_m();
        let step = Vec3::new(
            nice_step(hi.x - lo.x, 7.0),
            nice_step(hi.y - lo.y, 3.0),
            nice_step(hi.z - 0.0, 5.0),
        );
        let lo_r = Vec3::new(
            (lo.x / step.x).floor() * step.x,
            (lo.y / step.y).floor() * step.y,
            0.0,
        );
        let hi_r = Vec3::new(
            (hi.x / step.x).ceil() * step.x,
            (hi.y / step.y).ceil() * step.y,
            (hi.z / step.z).ceil() * step.z,
        );
        Axes {
            lo: lo_r,
            hi: hi_r,
            step,
            z0: scene.sea_level_m,
        }
    }

    fn x_values(&self) -> impl Iterator<Item = f32> + '_ {
        let n = ((self.hi.x - self.lo.x) / self.step.x).round() as i32;
        (0..=n).map(move |i| self.lo.x + i as f32 * self.step.x)
    }
    fn y_values(&self) -> impl Iterator<Item = f32> + '_ {
        let n = ((self.hi.y - self.lo.y) / self.step.y).round() as i32;
        (0..=n).map(move |i| self.lo.y + i as f32 * self.step.y)
    }
    fn z_values(&self) -> impl Iterator<Item = f32> + '_ {
        let n = (self.hi.z / self.step.z).round() as i32;
        (0..=n).map(move |i| i as f32 * self.step.z)
    }

    fn lines(&self, l: &mut Lines, cam: &Camera, vh: f32) {
        let c = palette::AXIS.linear();
        let z0 = self.z0;
        let (x0, x1, y0, y1) = (self.lo.x, self.hi.x, self.lo.y, self.hi.y);
        l.seg(Vec3::new(x0, y0, z0), Vec3::new(x1, y0, z0), c, 2.2);
        l.seg(Vec3::new(x1, y0, z0), Vec3::new(x1, y1, z0), c, 2.2);
        l.seg(Vec3::new(x0, y0, z0), Vec3::new(x0, y0, self.hi.z), c, 2.2);
        let inv = cam.unscale();
        let tick = |p: Vec3| 12.0 * cam.metres_per_pixel(p, vh);
        for x in self.x_values() {
            let p = Vec3::new(x, y0, z0);
            l.seg(p, p - Vec3::Y * tick(p) * inv.y, c, 2.0);
        }
        for y in self.y_values() {
            let p = Vec3::new(x1, y, z0);
            l.seg(p, p + Vec3::X * tick(p) * inv.x, c, 2.0);
        }
        for z in self.z_values() {
            let p = Vec3::new(x0, y0, z);
            l.seg(p, p - Vec3::X * tick(p) * inv.x, c, 2.0);
        }
    }

    /// Tick label anchors: the point, its text, and the screen direction to push the label.
    fn ticks(&self) -> Vec<(Vec3, String, Vec2)> {
        let mut v = Vec::new();
        for x in self.x_values() {
            v.push((
                Vec3::new(x, self.lo.y, self.z0),
                format!("{x:.0}"),
                Vec2::new(0.0, 1.0),
            ));
        }
        for y in self.y_values() {
            v.push((
                Vec3::new(self.hi.x, y, self.z0),
                format!("{y:.0}"),
                Vec2::new(1.0, 0.0),
            ));
        }
        for z in self.z_values() {
            v.push((
                Vec3::new(self.lo.x, self.lo.y, z),
                format!("{z:.0}"),
                Vec2::new(-1.0, 0.0),
            ));
        }
        v
    }

    fn titles(&self) -> [(Vec3, &'static str, Vec2); 3] {
        [
            (
                Vec3::new((self.lo.x + self.hi.x) / 2.0, self.lo.y, self.z0),
                "x (m)",
                Vec2::new(0.0, 1.0),
            ),
            (
                Vec3::new(self.hi.x, (self.lo.y + self.hi.y) / 2.0, self.z0),
                "y (m)",
                Vec2::new(1.3, 0.0),
            ),
            (
                Vec3::new(self.lo.x, self.lo.y, self.hi.z),
                "z (m)",
                Vec2::new(0.0, -0.8),
            ),
        ]
    }
}
