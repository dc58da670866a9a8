//! The renderer: draws a [`SceneSnapshot`] into any `wgpu::TextureView` (an offscreen texture or a window's surface)
//! with 4× MSAA and a reversed depth buffer. Each frame it builds the geometry of each viewport (the main picture and
//! the deck inset) on the CPU into reused buffers, uploads it, and records one render pass: sky, opaque meshes, sea,
//! translucent meshes, lines per viewport, then the labels over everything.

use super::axes::Axes;
use super::labels::build_labels;
use super::layout::viewports;
use super::markers::{build_marker_lines, build_marker_meshes};
use super::mesh::{Lines, OverlayVertex, Triangles};
use super::options::DrawOptions;
use super::paths::{build_glide_curtain, build_path_lines};
use super::pipelines::{
    DEPTH_FORMAT, GrowBuffer, Pipelines, VIEW_SLOTS, VIEW_STRIDE, ViewUniform, shadow_view,
    sky_clear, view_uniform,
};
use super::scene::{Scene, SceneSnapshot};
use super::sea_surface::GpuWave;
use super::ship_mesh::{HullCache, build_ship};
use super::text::{TextAtlas, text_scale};
use super::title::title_band;
use super::uav_mesh::build_uav_in_view;
use bytemuck::Zeroable;
use glam::Vec3;
use std::ops::Range;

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
    /// Whether its shadow map is drawn (views without a display scale, with the shadows layer).
    shadows: bool,
}

/// Draws scenes into texture views of one colour format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    samples: u32,
    pipes: Pipelines,
    overlay_bg: wgpu::BindGroup,
    atlas: TextAtlas,
    mesh_buf: GrowBuffer,
    line_buf: GrowBuffer,
    overlay_buf: GrowBuffer,
    tris: Triangles,
    lines: Lines,
    overlay: Vec<OverlayVertex>,
    targets: Option<Targets>,
    scratch: Vec<Vec3>,
    waves: Vec<GpuWave>,
    discs: Triangles,
    hull: HullCache,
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
        let pipes = Pipelines::new(device, format, samples);
        let atlas = TextAtlas::new(1.0);
        let overlay_bg = pipes.atlas_bind_group(device, queue, &atlas);
        let v = wgpu::BufferUsages::VERTEX;
        Renderer {
            format,
            samples,
            pipes,
            overlay_bg,
            atlas,
            mesh_buf: GrowBuffer::new(device, "triangles", v, 1 << 20),
            line_buf: GrowBuffer::new(device, "lines", v, 1 << 18),
            overlay_buf: GrowBuffer::new(device, "overlay", v, 1 << 18),
            tris: Triangles::default(),
            lines: Lines::default(),
            overlay: Vec::new(),
            targets: None,
            scratch: Vec::new(),
            waves: Vec::new(),
            discs: Triangles::default(),
            hull: HullCache::default(),
        }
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
        let scale = text_scale(size.1 as f32);
        if (scale - self.atlas.scale).abs() > 0.02 {
            self.atlas = TextAtlas::new(scale);
            self.overlay_bg = self.pipes.atlas_bind_group(device, queue, &self.atlas);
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

        let band = opts
            .labels
            .then(|| title_band(&self.atlas, scene, snap, opts, size));
        let views = viewports(
            scene,
            snap,
            opts,
            size,
            band.as_ref().map_or(&[][..], |b| &b.boxes),
        );

        self.tris.clear();
        self.lines.clear();
        self.overlay.clear();
        let mut draws = Vec::with_capacity(2);
        let mut uniforms = [ViewUniform::zeroed(); VIEW_SLOTS];
        for (vi, (cam, rect, overview)) in views.iter().enumerate() {
            let vh = rect[3];
            let t0 = self.tris.verts.len() as u32;
            if opts.layers.ship {
                build_ship(
                    &mut self.tris,
                    &mut self.hull,
                    &scene.ship,
                    scene.target_radius_m,
                    snap,
                    cam.unscale(),
                );
            }
            self.discs.clear();
            build_uav_in_view(
                &mut self.tris,
                &mut self.discs,
                scene,
                snap,
                cam,
                vh,
                *overview,
            );
            build_marker_meshes(&mut self.tris, scene, snap, cam, vh, &opts.layers);
            let t1 = self.tris.verts.len() as u32;
            self.tris.verts.extend_from_slice(&self.discs.verts);
            if opts.layers.glide_slope {
                build_glide_curtain(&mut self.tris, scene, &mut self.scratch);
            }
            let t2 = self.tris.verts.len() as u32;
            let l0 = self.lines.segs.len() as u32;
            build_path_lines(
                &mut self.lines,
                scene,
                snap,
                *overview,
                &opts.layers,
                &mut self.scratch,
            );
            build_marker_lines(
                &mut self.lines,
                scene,
                snap,
                cam,
                vh,
                *overview,
                &opts.layers,
            );
            if *overview {
                Axes::of(scene).lines(&mut self.lines, cam, vh);
            }
            let l1 = self.lines.segs.len() as u32;
            // shadows in the main view of cameras without a display scale (chase, deck, the app's orbit cameras):
            // the overview's small deck inset would pay a shadow pass for a few pixels of shadow
            let shadows =
                opts.layers.shadows && vi == 0 && cam.exaggeration == Vec3::ONE && t1 > t0;
            draws.push(ViewDraw {
                rect: *rect,
                tris_opaque: t0..t1,
                tris_alpha: t1..t2,
                lines: l0..l1,
                shadows,
            });
            uniforms[vi] = view_uniform(cam, scene, snap, *rect, px_scale);
            if shadows {
                let (m, p) = shadow_view(scene, snap);
                uniforms[vi].light_from_world = m;
                uniforms[vi].shadow = p;
            }
            if !opts.layers.sea_grid {
                uniforms[vi].fog[3] = 0.0;
            }
        }
        if let Some(band) = &band {
            build_labels(
                &mut self.overlay,
                &self.atlas,
                scene,
                snap,
                &views,
                size,
                opts,
                band,
            );
        }

        let mut bytes = [0u8; VIEW_STRIDE as usize * VIEW_SLOTS];
        for (i, u) in uniforms.iter().enumerate() {
            let b = bytemuck::bytes_of(u);
            bytes[i * VIEW_STRIDE as usize..i * VIEW_STRIDE as usize + b.len()].copy_from_slice(b);
        }
        queue.write_buffer(&self.pipes.view_buf, 0, &bytes);
        queue.write_buffer(
            &self.pipes.overlay_uniform,
            0,
            bytemuck::cast_slice(&[w, h, 0.0, 0.0]),
        );
        self.mesh_buf
            .write(device, queue, bytemuck::cast_slice(&self.tris.verts));
        self.line_buf
            .write(device, queue, bytemuck::cast_slice(&self.lines.segs));
        self.overlay_buf
            .write(device, queue, bytemuck::cast_slice(&self.overlay));

        let waves = opts.layers.waves && !scene.waves.is_calm();
        if waves {
            let header = scene
                .waves
                .pack(snap.t_s, scene.sea_level_m, &mut self.waves);
            queue.write_buffer(&self.pipes.waves_buf, 0, bytemuck::bytes_of(&header));
            queue.write_buffer(
                &self.pipes.waves_buf,
                std::mem::size_of_val(&header) as u64,
                bytemuck::cast_slice(&self.waves),
            );
        }

        // the shadow maps first: each view's opaque triangles seen from the sun
        for (i, d) in draws.iter().enumerate().filter(|(_, d)| d.shadows) {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.pipes.shadow_views[i],
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipes.shadow);
            pass.set_bind_group(0, &self.pipes.light_bgs[i], &[]);
            pass.set_vertex_buffer(0, self.mesh_buf.buf.slice(..));
            pass.draw(d.tris_opaque.clone(), 0..1);
        }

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
            pass.set_bind_group(0, &self.pipes.view_bgs[i], &[]);
            // the main view starts from the clear (the sky's horizon colour); an inset resets its depth with the sky
            if i > 0 {
                pass.set_pipeline(&self.pipes.sky);
                pass.draw(0..3, 0..1);
            }
            let (mesh, mesh_alpha, waves_pipe) = if d.shadows {
                (&self.pipes.mesh, &self.pipes.mesh_alpha, &self.pipes.waves)
            } else {
                let [m, a, w] = &self.pipes.plain;
                (m, a, w)
            };
            pass.set_pipeline(mesh);
            pass.set_vertex_buffer(0, self.mesh_buf.buf.slice(..));
            if !d.tris_opaque.is_empty() {
                pass.draw(d.tris_opaque.clone(), 0..1);
            }
            // the sea after the opaque meshes: the hull hides what it covers, and the depth test skips it
            if waves {
                pass.set_pipeline(waves_pipe);
                pass.set_bind_group(1, &self.pipes.waves_bg, &[]);
                pass.set_vertex_buffer(0, self.pipes.grid_buf.slice(..));
                pass.set_index_buffer(self.pipes.grid_idx_buf.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.pipes.grid_indices, 0, 0..1);
                pass.set_vertex_buffer(0, self.mesh_buf.buf.slice(..));
            } else {
                pass.set_pipeline(&self.pipes.sea);
                pass.draw(0..6, 0..1);
            }
            if !d.tris_alpha.is_empty() {
                pass.set_pipeline(mesh_alpha);
                pass.draw(d.tris_alpha.clone(), 0..1);
            }
            if !d.lines.is_empty() {
                pass.set_pipeline(&self.pipes.line);
                pass.set_vertex_buffer(0, self.line_buf.buf.slice(..));
                pass.draw(0..6, d.lines.clone());
            }
        }
        if !self.overlay.is_empty() {
            pass.set_viewport(0.0, 0.0, w, h, 0.0, 1.0);
            pass.set_scissor_rect(0, 0, size.0, size.1);
            pass.set_pipeline(&self.pipes.overlay);
            pass.set_bind_group(0, &self.overlay_bg, &[]);
            pass.set_vertex_buffer(0, self.overlay_buf.buf.slice(..));
            pass.draw(0..self.overlay.len() as u32, 0..1);
        }
    }
}
