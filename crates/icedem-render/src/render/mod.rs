//! The renderer the window, `icedem render` and `icedem video` share: particles as sphere
//! impostors (one instanced quad each, the sphere ray-traced in the fragment shader, so a
//! sphere is round at any zoom for 6 vertices), the structure and the water plane as
//! flat-shaded triangles, drawn into an offscreen colour + depth target ([`Target`]).
//!
//! The window shows the target's texture as an egui image (through a copy in the encoding
//! egui samples, [`Target::egui_view`]), the headless commands read it back
//! ([`Target::read`]): one drawing path for both, on any adapter that draws at WebGL2's
//! limits (GL included: nothing here needs texture view formats). Coordinates are f32 relative to a
//! scene origin the caller picks (see [`crate::scene`]), so a run 1 km from the world's
//! origin draws as precisely as one at it.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use crate::camera::Camera;

/// The colour format of a target: 8-bit sRGB, what PNG files and egui textures hold.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The format of the window's copy of a target (see [`Target`]).
const SHOWN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// One sphere to draw (20 bytes; the vertex buffer's instance stride).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Sphere {
    /// Centre in scene coordinates [m].
    pub centre: [f32; 3],
    /// Radius [m].
    pub radius: f32,
    /// sRGB and alpha, one byte each (red first).
    pub color: u32,
}
const _: () = assert!(std::mem::size_of::<Sphere>() == 20);

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view: [[f32; 4]; 4],
    proj: [[f32; 4]; 4],
    light: [f32; 4],
    params: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<CameraUniform>() == 160);

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct MeshUniform {
    offset: [f32; 4],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct MeshVertex {
    pos: [f32; 3],
    normal: [f32; 3],
}

/// How the scene looks, apart from the particles' own colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Background, sRGB.
    pub background: [u8; 3],
    /// Structure colour, sRGB, and opacity (255 opaque, 0 hidden).
    pub structure: [u8; 4],
    /// Water colour, sRGB, and opacity (0 hides the water).
    pub water: [u8; 4],
    /// Shading by a light; off, every surface shows its colour exactly (as on the colour bar).
    pub lighting: bool,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background: [255, 255, 255],
            structure: [150, 150, 160, 255],
            water: [40, 110, 190, 90],
            lighting: true,
        }
    }
}

/// An sRGB byte to linear light, for colours the GPU blends.
fn linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_rgba(c: [u8; 4]) -> [f32; 4] {
    [
        linear(c[0]),
        linear(c[1]),
        linear(c[2]),
        c[3] as f32 / 255.0,
    ]
}

/// A colour and depth target the scene is drawn into.
pub struct Target {
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    /// The window's copy of the picture as plain `Rgba8Unorm`, filled by [`Renderer::render`]
    /// (`None` for an offscreen target): egui samples its textures as sRGB-encoded values, so
    /// it must get the bytes undecoded (through an sRGB texture they would be linearised twice
    /// and look too dark). A second view of the same texels in that format would spare the
    /// copy, but needs texture view formats, which GL adapters lack.
    shown: Option<(wgpu::Texture, wgpu::TextureView)>,
    depth_view: wgpu::TextureView,
    size: (u32, u32),
}

impl Target {
    /// A target of `width` × `height` pixels (each at least 1) that the window shows
    /// ([`Target::egui_view`]).
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Target {
        Self::make(device, width, height, true)
    }

    /// A target of `width` × `height` pixels (each at least 1) only read back
    /// ([`Target::read`]): pictures and videos.
    pub fn offscreen(device: &wgpu::Device, width: u32, height: u32) -> Target {
        Self::make(device, width, height, false)
    }

    fn make(device: &wgpu::Device, width: u32, height: u32, shown: bool) -> Target {
        let size = wgpu::Extent3d {
            width: width.max(1),
            height: height.max(1),
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        use wgpu::TextureUsages as U;
        let color = texture(
            "scene colour",
            COLOR_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
        );
        let depth = texture("scene depth", DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        let shown = shown.then(|| {
            let t = texture(
                "scene shown",
                SHOWN_FORMAT,
                U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
            );
            let v = t.create_view(&Default::default());
            (t, v)
        });
        Target {
            color_view: color.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            color,
            shown,
            size: (size.width, size.height),
        }
    }

    /// Width and height [pixels].
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The picture as egui must sample it (sRGB-encoded bytes, undecoded). An offscreen
    /// target has no such copy: it gives its sRGB texture, which egui would show too dark.
    pub fn egui_view(&self) -> &wgpu::TextureView {
        self.shown.as_ref().map_or(&self.color_view, |(_, v)| v)
    }

    /// Reads the picture back: sRGB bytes, 4 per pixel, rows top to bottom.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, String> {
        let (w, h) = self.size;
        let row = w * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene read-back"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = device.create_command_encoder(&Default::default());
        enc.copy_texture_to_buffer(
            self.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([enc.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("the GPU did not finish the picture: {e}"))?;
        rx.recv()
            .map_err(|e| format!("the picture was not read back: {e}"))?
            .map_err(|e| format!("the picture was not read back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| format!("the picture was not read back: {e}"))?;
        let mut out = Vec::with_capacity((row * h) as usize);
        for y in 0..h as usize {
            let start = y * padded as usize;
            out.extend_from_slice(&data[start..start + row as usize]);
        }
        drop(data);
        buffer.unmap();
        Ok(out)
    }
}

/// A vertex buffer that grows to what it must hold.
struct Growing {
    buffer: wgpu::Buffer,
    capacity: u64,
    len: u32,
}

impl Growing {
    fn new(device: &wgpu::Device, label: &'static str) -> Growing {
        Growing {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 1024,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity: 1024,
            len: 0,
        }
    }

    fn upload<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        let bytes: &[u8] = bytemuck::cast_slice(items);
        if bytes.len() as u64 > self.capacity {
            let capacity = (bytes.len() as u64).next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("scene vertices"),
                size: capacity,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.capacity = capacity;
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        self.len = items.len() as u32;
    }
}

/// A mesh's vertices and its colour/offset uniform.
struct MeshDraw {
    vertices: Growing,
    uniform: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// A bind group layout of one uniform buffer seen by the vertex and fragment stages.
fn uniform_layout(device: &wgpu::Device, label: &str) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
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
    })
}

/// The bind group of the uniform buffer `buffer` in `layout` ([`uniform_layout`]).
fn uniform_bind(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffer: &wgpu::Buffer,
    label: &str,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    })
}

/// The depth test: whether a drawing writes depth, and how it compares.
fn depth(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// The pipeline drawing each [`Sphere`] instance as a billboard (`vs_sphere`, `fs_sphere`).
fn sphere_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    label: &str,
    depth_state: wgpu::DepthStencilState,
) -> wgpu::RenderPipeline {
    let sphere_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Unorm8x4];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_sphere"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Sphere>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &sphere_attrs,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(depth_state),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fs_sphere"),
            compilation_options: Default::default(),
            targets: &[Some(COLOR_FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The pipeline drawing flat-shaded [`MeshVertex`] triangles (`vs_mesh`, `fs_mesh`), alpha
/// blended where `blend`.
fn mesh_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    label: &str,
    blend: bool,
) -> wgpu::RenderPipeline {
    let mesh_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_mesh"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<MeshVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_attrs,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        // A see-through surface does not hide what is drawn after it.
        depth_stencil: Some(depth(!blend, wgpu::CompareFunction::Less)),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fs_mesh"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A mesh's empty vertex buffer and its uniform, bound in `layout` ([`uniform_layout`]).
fn mesh_draw(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &'static str,
) -> MeshDraw {
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: std::mem::size_of::<MeshUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = uniform_bind(device, layout, &uniform, label);
    MeshDraw {
        vertices: Growing::new(device, label),
        uniform,
        bind,
    }
}

/// The pipeline copying a target's picture into its window copy (`vs_blit`, `fs_blit`),
/// with the layout of its one texture.
fn blit_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("picture"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        }],
    });
    let blit_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("picture"),
        bind_group_layouts: &[Some(&blit_layout)],
        immediate_size: 0,
    });
    let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("shown copy"),
        layout: Some(&blit_pipeline_layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_blit"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fs_blit"),
            compilation_options: Default::default(),
            targets: &[Some(SHOWN_FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    (blit, blit_layout)
}

/// The pipelines and buffers of one scene.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    camera: wgpu::Buffer,
    camera_bind: wgpu::BindGroup,
    spheres: wgpu::RenderPipeline,
    overlay_spheres: wgpu::RenderPipeline,
    mesh_opaque: wgpu::RenderPipeline,
    mesh_blend: wgpu::RenderPipeline,
    particles: Growing,
    markers: Growing,
    structure: MeshDraw,
    water: MeshDraw,
    /// Copies a target's picture into its window copy, sRGB-encoding it (see [`Target`]).
    blit: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
}

impl Renderer {
    /// Builds the pipelines on `device`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Renderer {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let camera_layout = uniform_layout(device, "camera");
        let mesh_layout = uniform_layout(device, "mesh");
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bind = uniform_bind(device, &camera_layout, &camera, "camera");
        let sphere_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("spheres"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let mesh_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(&camera_layout), Some(&mesh_layout)],
            immediate_size: 0,
        });
        let sphere_pipeline = |label, depth_state| {
            sphere_pipeline(device, &shader, &sphere_layout, label, depth_state)
        };
        let mesh_pipeline =
            |label, blend| mesh_pipeline(device, &shader, &mesh_pipeline_layout, label, blend);
        let (blit, blit_layout) = blit_pipeline(device, &shader);
        Renderer {
            blit,
            blit_layout,
            spheres: sphere_pipeline("spheres", depth(true, wgpu::CompareFunction::Less)),
            // Markers (broken bonds) show through the ice they lie in.
            overlay_spheres: sphere_pipeline(
                "markers",
                depth(false, wgpu::CompareFunction::Always),
            ),
            mesh_opaque: mesh_pipeline("mesh", false),
            mesh_blend: mesh_pipeline("mesh, see-through", true),
            particles: Growing::new(device, "particles"),
            markers: Growing::new(device, "markers"),
            structure: mesh_draw(device, &mesh_layout, "structure"),
            water: mesh_draw(device, &mesh_layout, "water"),
            camera,
            camera_bind,
            device: device.clone(),
            queue: queue.clone(),
        }
    }

    /// The particles to draw.
    pub fn set_particles(&mut self, spheres: &[Sphere]) {
        self.particles.upload(&self.device, &self.queue, spheres);
    }

    /// Markers drawn over everything (broken bonds).
    pub fn set_markers(&mut self, spheres: &[Sphere]) {
        self.markers.upload(&self.device, &self.queue, spheres);
    }

    /// The structure's triangles at rest, in scene coordinates [m] (flat-shaded: each
    /// triangle gets its own three vertices and its normal).
    pub fn set_structure(&mut self, vertices: &[Vec3], triangles: &[[u32; 3]]) {
        let verts = flat(vertices, triangles);
        self.structure
            .vertices
            .upload(&self.device, &self.queue, &verts);
    }

    /// The water surface over `lo..hi` in x and y as a grid of `nx` × `ny` ≥ 2 × 2 nodes with
    /// heights `z` (row by row, x fastest), scene coordinates [m]. A still plane is the
    /// 2 × 2 grid. A grid whose heights do not match its size is ignored.
    pub fn set_water(&mut self, lo: [f32; 2], hi: [f32; 2], nx: usize, ny: usize, z: &[f32]) {
        if nx < 2 || ny < 2 || z.len() != nx * ny {
            return;
        }
        let node = |i: usize, j: usize| {
            Vec3::new(
                lo[0] + (hi[0] - lo[0]) * i as f32 / (nx - 1) as f32,
                lo[1] + (hi[1] - lo[1]) * j as f32 / (ny - 1) as f32,
                z[j * nx + i],
            )
        };
        let v: Vec<Vec3> = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| node(i, j)))
            .collect();
        let mut tris = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = (j * nx + i) as u32;
                let (b, c, d) = (a + 1, a + 1 + nx as u32, a + nx as u32);
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
        let verts = flat(&v, &tris);
        self.water
            .vertices
            .upload(&self.device, &self.queue, &verts);
    }

    /// Draws the scene into `target` as `camera` sees it; the structure is moved by
    /// `structure_offset` [m]. The rightmost `reserve_right` pixels get only the background
    /// (room for a colour bar beside the scene instead of over it).
    pub fn render(
        &self,
        target: &Target,
        camera: &Camera,
        style: &Style,
        structure_offset: Vec3,
        reserve_right: u32,
    ) {
        let (w, h) = target.size;
        let w = w.saturating_sub(reserve_right).max(1);
        self.write_uniforms(camera, style, structure_offset, w as f32 / h as f32);
        let bg = style.background.map(linear);
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0] as f64,
                            g: bg[1] as f64,
                            b: bg[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &target.depth_view,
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
            pass.set_viewport(0.0, 0.0, w as f32, h as f32, 0.0, 1.0);
            self.draw_scene(&mut pass, style);
        }
        if let Some((_, shown)) = &target.shown {
            self.copy_to_shown(&mut enc, &target.color_view, shown);
        }
        self.queue.submit([enc.finish()]);
    }

    /// The camera's uniform for a picture of width over height `aspect`, and the structure's
    /// (moved by `structure_offset` [m]) and water's colours.
    fn write_uniforms(&self, camera: &Camera, style: &Style, structure_offset: Vec3, aspect: f32) {
        let view = camera.view();
        let light = Vec3::new(-0.25, 0.35, 1.0).normalize();
        let cam = CameraUniform {
            view: view.to_cols_array_2d(),
            proj: camera.projection(aspect).to_cols_array_2d(),
            light: light.extend(0.0).to_array(),
            params: [
                camera.orthographic as u32 as f32,
                style.lighting as u32 as f32,
                0.3,
                0.0,
            ],
        };
        self.queue
            .write_buffer(&self.camera, 0, bytemuck::bytes_of(&cam));
        let mesh_uniform = |offset: Vec3, color: [u8; 4]| MeshUniform {
            offset: offset.extend(0.0).to_array(),
            color: linear_rgba(color),
        };
        self.queue.write_buffer(
            &self.structure.uniform,
            0,
            bytemuck::bytes_of(&mesh_uniform(structure_offset, style.structure)),
        );
        self.queue.write_buffer(
            &self.water.uniform,
            0,
            bytemuck::bytes_of(&mesh_uniform(Vec3::ZERO, style.water)),
        );
    }

    /// The particles, then the surfaces (opaque before see-through, the water last), then
    /// the markers over everything.
    fn draw_scene(&self, pass: &mut wgpu::RenderPass<'_>, style: &Style) {
        pass.set_bind_group(0, &self.camera_bind, &[]);
        if self.particles.len > 0 {
            pass.set_pipeline(&self.spheres);
            pass.set_vertex_buffer(0, self.particles.buffer.slice(..));
            pass.draw(0..6, 0..self.particles.len);
        }
        // Opaque surfaces before see-through ones, the water last.
        let mut meshes = Vec::with_capacity(2);
        if style.structure[3] > 0 {
            meshes.push((&self.structure, style.structure[3] == 255));
        }
        if style.water[3] > 0 {
            meshes.push((&self.water, style.water[3] == 255));
        }
        meshes.sort_by_key(|(_, opaque)| !opaque);
        for (m, opaque) in meshes {
            if m.vertices.len == 0 {
                continue;
            }
            pass.set_pipeline(if opaque {
                &self.mesh_opaque
            } else {
                &self.mesh_blend
            });
            pass.set_bind_group(1, &m.bind, &[]);
            pass.set_vertex_buffer(0, m.vertices.buffer.slice(..));
            pass.draw(0..m.vertices.len, 0..1);
        }
        if self.markers.len > 0 {
            pass.set_pipeline(&self.overlay_spheres);
            pass.set_vertex_buffer(0, self.markers.buffer.slice(..));
            pass.draw(0..6, 0..self.markers.len);
        }
    }

    /// Copies the picture `color` into the window's copy `shown`, sRGB-encoding it.
    fn copy_to_shown(
        &self,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        shown: &wgpu::TextureView,
    ) {
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("picture"),
            layout: &self.blit_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(color),
            }],
        });
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shown copy"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: shown,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.blit);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }

    /// The device the renderer draws with.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue the renderer submits to.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }
}

/// Each triangle's three corners with the triangle's unit normal (zero for a degenerate one);
/// an index outside `vertices` drops the triangle.
fn flat(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Vec<MeshVertex> {
    let mut out = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        let (Some(&a), Some(&b), Some(&c)) = (
            vertices.get(t[0] as usize),
            vertices.get(t[1] as usize),
            vertices.get(t[2] as usize),
        ) else {
            continue;
        };
        let n = (b - a).cross(c - a).normalize_or_zero().to_array();
        for p in [a, b, c] {
            out.push(MeshVertex {
                pos: p.to_array(),
                normal: n,
            });
        }
    }
    out
}

/// The projection × view matrix `camera` uses for a `width` × `height` picture (for
/// picking and for tests that find where a point lands).
///
/// `width` is the scene's part of the picture (less any room kept for a colour bar).
pub fn view_projection(camera: &Camera, width: u32, height: u32) -> Mat4 {
    camera.projection(width.max(1) as f32 / height.max(1) as f32) * camera.view()
}
