//! The wgpu side: device, pipelines, offscreen targets, one frame, readback.
//!
//! A frame is drawn in one render pass into a multisampled RGBA8 target
//! (4× where supported) that resolves into a single-sampled texture, which
//! is copied into a buffer whose rows are padded to wgpu's 256-byte copy
//! alignment and unpadded on the way into the image.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::{Arc, Mutex};

use bytemuck::{Pod, Zeroable};
use raster::RgbaImage;
use wgpu::util::DeviceExt;

use crate::canvas::Vertex2;
use crate::error::RenderError;
use crate::style::to_f32;
use raster::{ATLAS_SIZE, FontAtlas, Rgba8};

const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Ambient share of the 3D light.
const AMBIENT: f32 = 0.5;
/// The share of their distance by which 3D lines and see-through surfaces
/// are pulled towards the eye (2 cm at 10 m), so that where they lie on a
/// map surface they are drawn over it everywhere instead of in stripes.
const PULL: f32 = 2e-3;

/// A 3D vertex: world position (relative to the scene's local origin), face
/// normal (zero for unlit), straight RGBA.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct Vertex3 {
    pub pos: [f32; 3],
    pub normal: [i8; 4],
    pub colour: [u8; 4],
}

/// Indexed triangles.
#[derive(Default)]
pub(crate) struct Mesh {
    pub vertices: Vec<Vertex3>,
    pub indices: Vec<u32>,
}

/// The 3D layer of a frame.
pub(crate) struct WorldLayer {
    pub view_proj: [[f32; 4]; 4],
    /// The eye, in the layer's coordinates.
    pub eye: [f32; 3],
    /// Unit vector towards the light.
    pub light: [f32; 3],
    pub opaque: Mesh,
    /// Opaque triangles pulled towards the eye like lines (scan points,
    /// which often lie exactly on a map surface).
    pub markers: Mesh,
    /// Line list (pairs of vertices).
    pub lines: Vec<Vertex3>,
    /// Triangle list of see-through surfaces.
    pub translucent: Vec<Vertex3>,
    /// Vertex ranges of `translucent`, drawn in order, each first its back
    /// faces and then its front faces.
    pub translucent_parts: Vec<Range<u32>>,
}

/// An RGBA image drawn as a textured quad with nearest-texel sampling.
pub(crate) struct ImageLayer<'a> {
    pub rgba: &'a [u8],
    pub width: u32,
    pub height: u32,
    /// Two triangles in pixel space with texture coordinates.
    pub quad: [Vertex2; 6],
}

/// Everything one figure needs drawn, bottom layer first.
pub(crate) struct Frame<'a> {
    pub size: (u32, u32),
    pub clear: Rgba8,
    pub msaa: bool,
    pub world: Option<WorldLayer>,
    pub image: Option<ImageLayer<'a>>,
    pub overlay: &'a [Vertex2],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ScreenUniform {
    size: [f32; 2],
    pad: [f32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct WorldUniform {
    view_proj: [[f32; 4]; 4],
    light: [f32; 4],
    params: [f32; 4],
    eye: [f32; 4],
}

struct Pipelines {
    /// 2D over a 3D layer (the pass has depth).
    flat: wgpu::RenderPipeline,
    /// 2D alone (the pass has no depth attachment).
    flat_only: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    markers: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    see_through_back: wgpu::RenderPipeline,
    see_through_front: wgpu::RenderPipeline,
}

struct Targets {
    size: (u32, u32),
    samples: u32,
    msaa: Option<wgpu::TextureView>,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    depth: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// The device and everything that lives as long as it.
pub(crate) struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter's name and backend, for messages.
    pub adapter: String,
    msaa_4x: bool,
    shader: wgpu::ShaderModule,
    flat_layout: wgpu::BindGroupLayout,
    world_layout: wgpu::BindGroupLayout,
    pipelines: HashMap<u32, Pipelines>,
    sampler: wgpu::Sampler,
    atlas: wgpu::Texture,
    targets: Option<Targets>,
    uncaptured: Arc<Mutex<Vec<String>>>,
}

impl Gpu {
    /// Opens the first adapter wgpu offers (a GPU, else lavapipe).
    pub fn new() -> Result<Gpu, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            ..Default::default()
        };
        let adapter = pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let name = format!("{} ({:?})", info.name, info.backend);
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("render"),
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&descriptor)).map_err(|e| {
                RenderError::NoDevice {
                    adapter: name.clone(),
                    reason: e.to_string(),
                }
            })?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&uncaptured);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut errors) = sink.lock() {
                errors.push(e.to_string());
            }
        }));
        let msaa_4x = [COLOUR_FORMAT, DEPTH_FORMAT].iter().all(|&f| {
            adapter
                .get_texture_format_features(f)
                .flags
                .sample_count_supported(4)
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shaders"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders.wgsl").into()),
        });
        let flat_layout = flat_bind_group_layout(&device);
        let world_layout = world_bind_group_layout(&device);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("nearest"),
            ..Default::default()
        });
        let atlas =
            device.create_texture(&texture_descriptor("font atlas", (ATLAS_SIZE, ATLAS_SIZE)));
        Ok(Gpu {
            device,
            queue,
            adapter: name,
            msaa_4x,
            shader,
            flat_layout,
            world_layout,
            pipelines: HashMap::new(),
            sampler,
            atlas,
            targets: None,
            uncaptured,
        })
    }

    /// The largest width or height this device renders.
    pub fn max_dimension(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// Checks an image size against the device before any work is done.
    pub fn check_size(&self, size: (u32, u32)) -> Result<(), RenderError> {
        let (width, height) = size;
        let invalid = |reason: String| {
            Err(RenderError::InvalidSize {
                width,
                height,
                reason,
            })
        };
        if width == 0 || height == 0 {
            return invalid("both sides must be at least one pixel".into());
        }
        let max = self.max_dimension();
        if width > max || height > max {
            return invalid(format!("this device renders at most {max} pixels a side"));
        }
        let bytes = u64::from(padded_row(width)) * u64::from(height);
        let max_buffer = self.device.limits().max_buffer_size;
        if bytes > max_buffer {
            return invalid(format!(
                "the readback needs {bytes} bytes, beyond this device's {max_buffer}-byte buffer limit"
            ));
        }
        Ok(())
    }

    /// Checks that every buffer the frame needs fits the device.
    fn check_buffers(&self, frame: &Frame) -> Result<(), RenderError> {
        let max = self.device.limits().max_buffer_size;
        let bytes = |what: &str, n: usize, each: usize| {
            (what.to_owned(), (n as u64).saturating_mul(each as u64))
        };
        let mut needs = vec![bytes(
            "overlay",
            frame.overlay.len(),
            std::mem::size_of::<Vertex2>(),
        )];
        if let Some(w) = &frame.world {
            let v3 = std::mem::size_of::<Vertex3>();
            needs.push(bytes("map mesh", w.opaque.vertices.len(), v3));
            needs.push(bytes("map mesh indices", w.opaque.indices.len(), 4));
            needs.push(bytes("scan points", w.markers.vertices.len(), v3));
            needs.push(bytes("obstacle outlines", w.lines.len(), v3));
            needs.push(bytes("obstacle surfaces", w.translucent.len(), v3));
        }
        match needs.into_iter().find(|(_, n)| *n > max) {
            Some((what, n)) => Err(RenderError::InvalidScene(format!(
                "the {what} needs {n} bytes, beyond this device's {max}-byte buffer limit"
            ))),
            None => Ok(()),
        }
    }

    /// Draws a frame and reads it back.
    pub fn draw(&mut self, frame: &Frame, atlas: &mut FontAtlas) -> Result<RgbaImage, RenderError> {
        self.check_size(frame.size)?;
        if let Some(image) = &frame.image {
            self.check_size((image.width, image.height))
                .map_err(|e| RenderError::InvalidScene(format!("map image: {e}")))?;
        }
        self.check_buffers(frame)?;
        let samples = if frame.msaa && self.msaa_4x { 4 } else { 1 };
        let scopes = [
            self.device.push_error_scope(wgpu::ErrorFilter::Validation),
            self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory),
            self.device.push_error_scope(wgpu::ErrorFilter::Internal),
        ];
        let drawn = self.encode_and_submit(frame, atlas, samples);
        let mut errors: Vec<String> = Vec::new();
        for scope in scopes.into_iter().rev() {
            if let Some(e) = pollster::block_on(scope.pop()) {
                errors.push(e.to_string());
            }
        }
        if let Ok(mut uncaptured) = self.uncaptured.lock() {
            errors.append(&mut uncaptured);
        }
        if !errors.is_empty() {
            // Whatever the failure left behind is rebuilt on the next frame.
            self.targets = None;
            return Err(RenderError::Gpu(errors.join("; ")));
        }
        drawn?;
        self.read_back()
    }

    fn encode_and_submit(
        &mut self,
        frame: &Frame,
        atlas: &mut FontAtlas,
        samples: u32,
    ) -> Result<(), RenderError> {
        self.ensure_targets(frame.size, samples);
        self.ensure_pipelines(samples);
        if atlas.dirty {
            self.upload(&self.atlas, &atlas.pixels, (ATLAS_SIZE, ATLAS_SIZE));
            atlas.dirty = false;
        }
        let (Some(targets), Some(pipelines)) =
            (self.targets.as_ref(), self.pipelines.get(&samples))
        else {
            return Err(RenderError::Gpu("render targets were not created".into()));
        };
        let screen = ScreenUniform {
            size: [frame.size.0 as f32, frame.size.1 as f32],
            pad: [0.0; 2],
        };
        let screen_buffer = self.uniform(bytemuck::bytes_of(&screen));
        let atlas_view = self.atlas.create_view(&Default::default());
        let atlas_group = self.flat_group(&screen_buffer, &atlas_view);
        let overlay = self.vertex_buffer("overlay", bytemuck::cast_slice(frame.overlay));

        let image = frame.image.as_ref().map(|layer| {
            let texture = self.device.create_texture(&texture_descriptor(
                "map image",
                (layer.width, layer.height),
            ));
            self.upload(&texture, layer.rgba, (layer.width, layer.height));
            let view = texture.create_view(&Default::default());
            let group = self.flat_group(&screen_buffer, &view);
            (
                group,
                self.vertex_buffer("map quad", bytemuck::cast_slice(&layer.quad)),
            )
        });
        let world = frame.world.as_ref().map(|w| self.world_buffers(w));

        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            // The samples themselves are not needed once resolved.
            let (view, resolve_target, store) = match &targets.msaa {
                Some(msaa) => (msaa, Some(&targets.resolve_view), wgpu::StoreOp::Discard),
                None => (&targets.resolve_view, None, wgpu::StoreOp::Store),
            };
            let [r, g, b, a] = to_f32(frame.clear).map(f64::from);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("figure"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store,
                    },
                })],
                // Flat figures need no depth (and save its multisampled clear).
                depth_stencil_attachment: frame.world.as_ref().map(|_| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view: &targets.depth,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let (Some(layer), Some(buffers)) = (&frame.world, &world) {
                draw_world(&mut pass, pipelines, layer, buffers);
            }
            pass.set_pipeline(if frame.world.is_some() {
                &pipelines.flat
            } else {
                &pipelines.flat_only
            });
            if let Some((group, quad)) = &image {
                pass.set_bind_group(0, group, &[]);
                pass.set_vertex_buffer(0, quad.slice(..));
                pass.draw(0..6, 0..1);
            }
            if !frame.overlay.is_empty() {
                pass.set_bind_group(0, &atlas_group, &[]);
                pass.set_vertex_buffer(0, overlay.slice(..));
                pass.draw(0..frame.overlay.len() as u32, 0..1);
            }
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &targets.resolve,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &targets.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(targets.padded_row),
                    rows_per_image: Some(frame.size.1),
                },
            },
            extent(frame.size),
        );
        self.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Reads the frame back; after a failure the targets are rebuilt on the
    /// next frame, so a buffer left mapped or pending cannot poison it.
    fn read_back(&mut self) -> Result<RgbaImage, RenderError> {
        let image = self.read_targets();
        if image.is_err() {
            self.targets = None;
        }
        image
    }

    fn read_targets(&self) -> Result<RgbaImage, RenderError> {
        let Some(targets) = self.targets.as_ref() else {
            return Err(RenderError::Gpu("render targets were not created".into()));
        };
        let (width, height) = targets.size;
        let slice = targets.readback.slice(..);
        let mapped = Arc::new(Mutex::new(None));
        let done = Arc::clone(&mapped);
        slice.map_async(wgpu::MapMode::Read, move |result| {
            if let Ok(mut slot) = done.lock() {
                *slot = Some(result);
            }
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(format!("waiting for the frame: {e}")))?;
        let outcome = mapped.lock().ok().and_then(|mut slot| slot.take());
        match outcome {
            Some(Ok(())) => {}
            Some(Err(e)) => {
                return Err(RenderError::Gpu(format!(
                    "mapping the readback buffer: {e}"
                )));
            }
            None => {
                return Err(RenderError::Gpu(
                    "the readback buffer was never mapped".into(),
                ));
            }
        }
        let row = width as usize * 4;
        let mut pixels = Vec::with_capacity(row * height as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Gpu(format!("reading the readback buffer: {e}")))?;
            for padded in view
                .chunks(targets.padded_row as usize)
                .take(height as usize)
            {
                pixels.extend_from_slice(&padded[..row]);
            }
        }
        targets.readback.unmap();
        RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| RenderError::Gpu("the readback was shorter than the image".into()))
    }

    fn world_buffers(&self, layer: &WorldLayer) -> WorldBuffers {
        let uniform = WorldUniform {
            view_proj: layer.view_proj,
            light: [layer.light[0], layer.light[1], layer.light[2], 0.0],
            params: [AMBIENT, PULL, 0.0, 0.0],
            eye: [layer.eye[0], layer.eye[1], layer.eye[2], 1.0],
        };
        let uniform = self.uniform(bytemuck::bytes_of(&uniform));
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("world"),
            layout: &self.world_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        WorldBuffers {
            group,
            opaque: self.mesh_buffers("opaque", &layer.opaque),
            markers: self.mesh_buffers("markers", &layer.markers),
            lines: self.vertex_buffer("lines", bytemuck::cast_slice(&layer.lines)),
            translucent: self
                .vertex_buffer("translucent", bytemuck::cast_slice(&layer.translucent)),
        }
    }

    fn ensure_targets(&mut self, size: (u32, u32), samples: u32) {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.size == size && t.samples == samples)
        {
            return;
        }
        let attachment = |label, format, samples| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent(size),
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let resolve = attachment("resolved", COLOUR_FORMAT, 1);
        let msaa = (samples > 1).then(|| {
            attachment("multisampled", COLOUR_FORMAT, samples).create_view(&Default::default())
        });
        let depth = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: extent(size),
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let padded_row = padded_row(size.0);
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(size.1),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        self.targets = Some(Targets {
            size,
            samples,
            msaa,
            resolve_view: resolve.create_view(&Default::default()),
            resolve,
            depth: depth.create_view(&Default::default()),
            readback,
            padded_row,
        });
    }

    fn ensure_pipelines(&mut self, samples: u32) {
        if !self.pipelines.contains_key(&samples) {
            let built = self.build_pipelines(samples);
            self.pipelines.insert(samples, built);
        }
    }

    fn build_pipelines(&self, samples: u32) -> Pipelines {
        let layout = |group: &wgpu::BindGroupLayout| {
            self.device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: None,
                    bind_group_layouts: &[Some(group)],
                    immediate_size: 0,
                })
        };
        let flat_layout = layout(&self.flat_layout);
        let world_layout = layout(&self.world_layout);
        let flat_attributes =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4];
        let world_attributes =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Snorm8x4, 2 => Unorm8x4];
        let flat_vertices = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex2>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &flat_attributes,
        };
        let world_vertices = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex3>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &world_attributes,
        };
        let spec = PipelineSpec {
            samples,
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull: None,
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: false,
            depth: true,
        };
        let flat = PipelineSpec {
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            blend: true,
            ..spec
        };
        let solid = PipelineSpec {
            cull: Some(wgpu::Face::Back),
            ..spec
        };
        let see_through = PipelineSpec {
            depth_write: false,
            blend: true,
            ..spec
        };
        Pipelines {
            flat: self.pipeline(&flat_layout, ("vs_2d", &flat_vertices), flat),
            flat_only: self.pipeline(
                &flat_layout,
                ("vs_2d", &flat_vertices),
                PipelineSpec {
                    depth: false,
                    ..flat
                },
            ),
            // Opaque geometry is closed or faces the eye, wound
            // counter-clockwise seen from outside: back faces are hidden.
            opaque: self.pipeline(&world_layout, ("vs_3d", &world_vertices), solid),
            markers: self.pipeline(&world_layout, ("vs_pulled", &world_vertices), solid),
            lines: self.pipeline(
                &world_layout,
                ("vs_pulled", &world_vertices),
                PipelineSpec {
                    topology: wgpu::PrimitiveTopology::LineList,
                    depth_compare: wgpu::CompareFunction::LessEqual,
                    blend: true,
                    ..spec
                },
            ),
            see_through_back: self.pipeline(
                &world_layout,
                ("vs_pulled", &world_vertices),
                PipelineSpec {
                    cull: Some(wgpu::Face::Front),
                    ..see_through
                },
            ),
            see_through_front: self.pipeline(
                &world_layout,
                ("vs_pulled", &world_vertices),
                PipelineSpec {
                    cull: Some(wgpu::Face::Back),
                    ..see_through
                },
            ),
        }
    }

    fn pipeline(
        &self,
        layout: &wgpu::PipelineLayout,
        (entry, vertices): (&str, &wgpu::VertexBufferLayout),
        spec: PipelineSpec,
    ) -> wgpu::RenderPipeline {
        let fragment_entry = if entry == "vs_2d" { "fs_2d" } else { "fs_3d" };
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertices.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    topology: spec.topology,
                    cull_mode: spec.cull,
                    ..Default::default()
                },
                depth_stencil: spec.depth.then(|| wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(spec.depth_write),
                    depth_compare: Some(spec.depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: spec.samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(fragment_entry),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOUR_FORMAT,
                        blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    fn upload(&self, texture: &wgpu::Texture, rgba: &[u8], size: (u32, u32)) {
        self.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(size.0 * 4),
                rows_per_image: Some(size.1),
            },
            extent(size),
        );
    }

    fn mesh_buffers(&self, label: &str, mesh: &Mesh) -> (wgpu::Buffer, wgpu::Buffer) {
        let indices = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: nonempty(bytemuck::cast_slice(&mesh.indices)),
                usage: wgpu::BufferUsages::INDEX,
            });
        (
            self.vertex_buffer(label, bytemuck::cast_slice(&mesh.vertices)),
            indices,
        )
    }

    fn uniform(&self, bytes: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("uniform"),
                contents: bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    fn vertex_buffer(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: nonempty(bytes),
                usage: wgpu::BufferUsages::VERTEX,
            })
    }

    fn flat_group(&self, screen: &wgpu::Buffer, view: &wgpu::TextureView) -> wgpu::BindGroup {
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("flat"),
            layout: &self.flat_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: screen.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }
}

struct WorldBuffers {
    group: wgpu::BindGroup,
    /// Vertices and indices.
    opaque: (wgpu::Buffer, wgpu::Buffer),
    markers: (wgpu::Buffer, wgpu::Buffer),
    lines: wgpu::Buffer,
    translucent: wgpu::Buffer,
}

#[derive(Clone, Copy)]
struct PipelineSpec {
    samples: u32,
    topology: wgpu::PrimitiveTopology,
    cull: Option<wgpu::Face>,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: bool,
    /// Whether the pass has a depth attachment.
    depth: bool,
}

fn draw_world(
    pass: &mut wgpu::RenderPass,
    pipelines: &Pipelines,
    layer: &WorldLayer,
    buffers: &WorldBuffers,
) {
    pass.set_bind_group(0, &buffers.group, &[]);
    for (pipeline, mesh, (vertices, indices)) in [
        (&pipelines.opaque, &layer.opaque, &buffers.opaque),
        (&pipelines.markers, &layer.markers, &buffers.markers),
    ] {
        if !mesh.indices.is_empty() {
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.indices.len() as u32, 0, 0..1);
        }
    }
    if !layer.lines.is_empty() {
        pass.set_pipeline(&pipelines.lines);
        pass.set_vertex_buffer(0, buffers.lines.slice(..));
        pass.draw(0..layer.lines.len() as u32, 0..1);
    }
    if !layer.translucent.is_empty() {
        pass.set_vertex_buffer(0, buffers.translucent.slice(..));
        for part in &layer.translucent_parts {
            pass.set_pipeline(&pipelines.see_through_back);
            pass.draw(part.clone(), 0..1);
            pass.set_pipeline(&pipelines.see_through_front);
            pass.draw(part.clone(), 0..1);
        }
    }
}

fn flat_bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("flat"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: uniform_binding(),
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
    })
}

fn world_bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("world"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: uniform_binding(),
            count: None,
        }],
    })
}

fn uniform_binding() -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn texture_descriptor(label: &str, size: (u32, u32)) -> wgpu::TextureDescriptor<'_> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: extent(size),
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOUR_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    }
}

fn extent((width, height): (u32, u32)) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    }
}

/// Bytes per row of the readback buffer: four per pixel, rounded up to
/// wgpu's copy alignment.
fn padded_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(align) * align
}

/// wgpu buffers may not be empty; an empty draw gets four zero bytes.
fn nonempty(bytes: &[u8]) -> &[u8] {
    if bytes.is_empty() { &[0; 4] } else { bytes }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_the_copy_alignment() {
        assert_eq!(padded_row(1), 256);
        assert_eq!(padded_row(64), 256);
        assert_eq!(padded_row(65), 512);
        assert_eq!(padded_row(1600), 6400);
        assert_eq!(padded_row(201), 1024);
    }
}
