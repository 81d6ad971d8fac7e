//! The scene renderer: one trait-free struct with `resize` and `render`, used by every tier.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

use super::gpu::Gpu;
use crate::camera::OrbitCamera;
use crate::scene::{MeshData, Vertex};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GpuVertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 3],
}

impl From<&Vertex> for GpuVertex {
    fn from(v: &Vertex) -> Self {
        Self {
            position: v.position,
            normal: v.normal,
            color: v.color,
        }
    }
}

/// How a mesh slot is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// Lit and depth tested: the body and the object.
    Lit,
    /// Unlit, in its own colour, depth tested: marks on the ground (the trajectory).
    Flat,
    /// Unlit, drawn last over everything (no depth test): the skeleton.
    Overlay,
}

struct GpuMesh {
    layer: Layer,
    vertices: wgpu::Buffer,
    vertex_count: usize,
    indices: wgpu::Buffer,
    index_count: u32,
}

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const GROUND_HALF_SIZE: f32 = 40.0;

pub struct Renderer {
    gpu: Gpu,
    config: wgpu::SurfaceConfiguration,
    encode_srgb_in_shader: bool,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    mesh_pipeline: wgpu::RenderPipeline,
    flat_pipeline: wgpu::RenderPipeline,
    overlay_pipeline: wgpu::RenderPipeline,
    ground_pipeline: wgpu::RenderPipeline,
    ground: wgpu::Buffer,
    depth: wgpu::TextureView,
    /// One slot per mesh given to [`Renderer::set_meshes`]; `None` for an empty one.
    meshes: Vec<Option<GpuMesh>>,
    /// Reused for vertex uploads.
    staging: Vec<GpuVertex>,
}

fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

impl Renderer {
    pub fn new(gpu: Gpu, width: u32, height: u32) -> Result<Self, String> {
        let (width, height) = clamp_size(&gpu, width, height);
        let mut config = gpu
            .surface
            .get_default_config(&gpu.adapter, width, height)
            .ok_or("the surface does not support this adapter")?;
        let caps = gpu.surface.get_capabilities(&gpu.adapter);
        if let Some(srgb) = caps.formats.iter().copied().find(|f| f.is_srgb()) {
            config.format = srgb;
        }
        let encode_srgb_in_shader = !config.format.is_srgb();
        gpu.surface.configure(&gpu.device, &config);

        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/scene.wgsl").into()),
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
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
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let mesh_attributes =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let ground_attributes = wgpu::vertex_attr_array![0 => Float32x3];
        let make_pipeline = |label: &str,
                             vs: &str,
                             fs: &str,
                             buffer: wgpu::VertexBufferLayout<'_>,
                             cull: Option<wgpu::Face>,
                             depth_tested: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    buffers: &[Some(buffer)],
                    compilation_options: Default::default(),
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_tested),
                    depth_compare: Some(if depth_tested {
                        wgpu::CompareFunction::Less
                    } else {
                        wgpu::CompareFunction::Always
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    targets: &[Some(config.format.into())],
                    compilation_options: Default::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_layout = || wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<GpuVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &mesh_attributes,
        };
        let mesh_pipeline = make_pipeline("mesh", "mesh_vs", "mesh_fs", mesh_layout(), None, true);
        let flat_pipeline = make_pipeline("flat", "mesh_vs", "flat_fs", mesh_layout(), None, true);
        let overlay_pipeline =
            make_pipeline("overlay", "mesh_vs", "flat_fs", mesh_layout(), None, false);
        let ground_pipeline = make_pipeline(
            "ground",
            "ground_vs",
            "ground_fs",
            wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &ground_attributes,
            },
            None,
            true,
        );
        let s = GROUND_HALF_SIZE;
        let ground_vertices: [[f32; 3]; 6] = [
            [-s, 0.0, -s],
            [-s, 0.0, s],
            [s, 0.0, s],
            [-s, 0.0, -s],
            [s, 0.0, s],
            [s, 0.0, -s],
        ];
        let ground = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("ground"),
            contents: bytemuck::cast_slice(&ground_vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let depth = depth_view(device, config.width, config.height);
        Ok(Self {
            gpu,
            config,
            encode_srgb_in_shader,
            frame_buffer,
            frame_bind_group,
            mesh_pipeline,
            flat_pipeline,
            overlay_pipeline,
            ground_pipeline,
            ground,
            depth,
            meshes: Vec::new(),
            staging: Vec::new(),
        })
    }

    pub fn canvas(&self) -> &web_sys::HtmlCanvasElement {
        &self.gpu.canvas
    }

    /// Replaces the drawn meshes. Slot `i` holds `meshes[i]`, drawn in its layer (nothing is
    /// drawn for an empty one), and can be moved later with [`Self::update_vertices`].
    pub fn set_meshes(&mut self, meshes: &[(MeshData, Layer)]) {
        self.meshes = meshes
            .iter()
            .map(|(m, layer)| self.upload(m, *layer))
            .collect();
    }

    /// Replaces the mesh in slot `slot` only (new buffers, so the vertex count may change).
    /// Fails when there is no such slot.
    pub fn set_mesh(&mut self, slot: usize, mesh: &MeshData, layer: Layer) -> Result<(), String> {
        let uploaded = self.upload(mesh, layer);
        let Some(entry) = self.meshes.get_mut(slot) else {
            return Err(format!("no mesh slot {slot}"));
        };
        *entry = uploaded;
        Ok(())
    }

    /// GPU buffers for one mesh, or `None` for an empty one (nothing to draw).
    fn upload(&self, m: &MeshData, layer: Layer) -> Option<GpuMesh> {
        if m.indices.is_empty() || m.vertices.is_empty() {
            return None;
        }
        let vertices: Vec<GpuVertex> = m.vertices.iter().map(GpuVertex::from).collect();
        Some(GpuMesh {
            layer,
            vertices: self
                .gpu
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("mesh vertices"),
                    contents: bytemuck::cast_slice(&vertices),
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                }),
            vertex_count: vertices.len(),
            indices: self
                .gpu
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("mesh indices"),
                    contents: bytemuck::cast_slice(&m.indices),
                    usage: wgpu::BufferUsages::INDEX,
                }),
            index_count: m.indices.len() as u32,
        })
    }

    /// Overwrites the vertices of mesh slot `slot` (same count and triangles, new positions,
    /// normals or colours), uploaded with `queue.write_buffer`. Fails when the slot is empty or
    /// the count differs.
    pub fn update_vertices(&mut self, slot: usize, vertices: &[Vertex]) -> Result<(), String> {
        let Some(Some(mesh)) = self.meshes.get(slot) else {
            return Err(format!("no mesh in slot {slot}"));
        };
        if mesh.vertex_count != vertices.len() {
            return Err(format!(
                "slot {slot} holds {} vertices, not {}",
                mesh.vertex_count,
                vertices.len()
            ));
        }
        self.staging.clear();
        self.staging.extend(vertices.iter().map(GpuVertex::from));
        self.gpu
            .queue
            .write_buffer(&mesh.vertices, 0, bytemuck::cast_slice(&self.staging));
        Ok(())
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        let (width, height) = clamp_size(&self.gpu, width, height);
        if (width, height) == self.size() {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.gpu.canvas.set_width(width);
        self.gpu.canvas.set_height(height);
        self.gpu.surface.configure(&self.gpu.device, &self.config);
        self.depth = depth_view(&self.gpu.device, width, height);
    }

    /// Draws one frame. Returns whether a frame was presented.
    pub fn render(&mut self, camera: &OrbitCamera) -> bool {
        let frame = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.gpu.surface.configure(&self.gpu.device, &self.config);
                return false;
            }
            _ => return false,
        };
        let aspect = self.config.width as f32 / self.config.height.max(1) as f32;
        let light = Vec3::new(0.4, 1.0, 0.6).normalize();
        let uniform = FrameUniform {
            clip_from_world: camera.clip_from_world(aspect).to_cols_array_2d(),
            eye: camera.eye().extend(1.0).to_array(),
            light: [
                light.x,
                light.y,
                light.z,
                if self.encode_srgb_in_shader { 1.0 } else { 0.0 },
            ],
        };
        self.gpu
            .queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniform));
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.64,
                            g: 0.70,
                            b: 0.76,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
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
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            pass.set_pipeline(&self.ground_pipeline);
            pass.set_vertex_buffer(0, self.ground.slice(..));
            pass.draw(0..6, 0..1);
            // Overlays last, so that they are over everything drawn before them.
            for (layer, pipeline) in [
                (Layer::Lit, &self.mesh_pipeline),
                (Layer::Flat, &self.flat_pipeline),
                (Layer::Overlay, &self.overlay_pipeline),
            ] {
                pass.set_pipeline(pipeline);
                for mesh in self.meshes.iter().flatten().filter(|m| m.layer == layer) {
                    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..mesh.index_count, 0, 0..1);
                }
            }
        }
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.queue.present(frame);
        true
    }
}

fn clamp_size(gpu: &Gpu, width: u32, height: u32) -> (u32, u32) {
    let max = gpu.device.limits().max_texture_dimension_2d;
    (width.clamp(1, max), height.clamp(1, max))
}
