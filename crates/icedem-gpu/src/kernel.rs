//! Compute pipelines and buffers: the small layer every stage's kernel is built on.
//!
//! A kernel is one WGSL entry point over a list of storage (or uniform) buffers, bound in
//! order at `@group(0) @binding(i)`. Work items are numbered 0..n over a 2D grid of
//! workgroups, because a dispatch may have at most 65,535 workgroups per dimension
//! (DESIGN.md "GPU limits"); `common.wgsl`'s `item()` turns the grid position back into the
//! item number.

use crate::device::{Gpu, GpuError};
use bytemuck::Pod;
use wgpu::util::DeviceExt;

/// Threads per workgroup; the `WORKGROUP` of `common.wgsl` (kept equal by a test).
pub const WORKGROUP: u32 = 64;
/// Workgroups per dispatch dimension, at most (WebGPU's limit).
const MAX_GROUPS: u32 = 65_535;

/// The shared WGSL prelude: the workgroup size and the item index of a 2D grid (the part
/// `icedem::common` of the library, [`crate::shader`]).
pub const COMMON_WGSL: &str = include_str!("common.wgsl");

/// How a kernel uses one of its buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    ReadWrite,
    /// `var<uniform>`.
    Uniform,
}

/// One compiled entry point and the layout of its buffers.
pub struct Kernel {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    label: String,
}

impl Kernel {
    /// Compiles `entry` of the WGSL `source` (the kernel's own text: the library, prelude
    /// included, is composed in by [`crate::shader`]) with its buffers at bindings 0, 1, … in
    /// the order of `access`.
    pub fn new(gpu: &Gpu, label: &str, source: &str, entry: &str, access: &[Access]) -> Kernel {
        let module = shader_module(gpu, label, source);
        let entries: Vec<wgpu::BindGroupLayoutEntry> = access
            .iter()
            .enumerate()
            .map(|(i, a)| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: match a {
                        Access::Read => wgpu::BufferBindingType::Storage { read_only: true },
                        Access::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                        Access::Uniform => wgpu::BufferBindingType::Uniform,
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout = gpu
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &entries,
            });
        let pipeline_layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
        let pipeline = gpu
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        Kernel {
            pipeline,
            layout,
            label: label.to_string(),
        }
    }

    /// Compiles `entry` of `source` (composed with the library as in [`Kernel::new`]) with
    /// the layout the shader declares: bind its buffers with [`Kernel::bind_at`] by binding
    /// number. A stage keeps its kernels in one file with distinct binding numbers, so each
    /// entry point binds only the buffers it uses.
    pub fn auto(gpu: &Gpu, label: &str, source: &str, entry: &str) -> Kernel {
        let module = shader_module(gpu, label, source);
        let pipeline = gpu
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        let layout = pipeline.get_bind_group_layout(0);
        Kernel {
            pipeline,
            layout,
            label: format!("{label}::{entry}"),
        }
    }

    /// Binds `(binding, buffer)` pairs.
    pub fn bind_at(&self, gpu: &Gpu, buffers: &[(u32, &wgpu::Buffer)]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: *i,
                resource: b.as_entire_binding(),
            })
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Binds the entries of a stage's binding table `buffers` whose binding is in `uses`
    /// (a kernel's auto layout holds only the bindings its entry point uses).
    pub fn bind_used(
        &self,
        gpu: &Gpu,
        buffers: &[(u32, &wgpu::Buffer)],
        uses: &[u32],
    ) -> wgpu::BindGroup {
        let bound: Vec<(u32, &wgpu::Buffer)> = buffers
            .iter()
            .filter(|(b, _)| uses.contains(b))
            .cloned()
            .collect();
        self.bind_at(gpu, &bound)
    }

    /// Records a dispatch of exactly one workgroup (a one-thread bookkeeping kernel).
    pub fn dispatch_one(&self, pass: &mut wgpu::ComputePass<'_>, group: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Records a dispatch of `groups` workgroups of the kernel's own size, on a 2D grid.
    pub fn dispatch_groups(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        group: &wgpu::BindGroup,
        groups: u32,
    ) {
        if groups == 0 {
            return;
        }
        let (x, y) = groups_grid(groups);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// Binds `buffers` in binding order.
    pub fn bind(&self, gpu: &Gpu, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Records a dispatch of `items` work items.
    pub fn dispatch(&self, pass: &mut wgpu::ComputePass<'_>, group: &wgpu::BindGroup, items: u32) {
        if items == 0 {
            return;
        }
        let (x, y) = grid(items);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// Records a dispatch whose workgroup counts the GPU wrote into `args` at byte `offset`
    /// (three u32: x, y, z; zeros dispatch nothing).
    pub fn dispatch_indirect(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        group: &wgpu::BindGroup,
        args: &wgpu::Buffer,
        offset: u64,
    ) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups_indirect(args, offset);
    }

    /// Runs `items` work items now and waits for them (tests, one-off passes).
    pub fn run(&self, gpu: &Gpu, group: &wgpu::BindGroup, items: u32) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&self.label),
                timestamp_writes: None,
            });
            self.dispatch(&mut pass, group, items);
        }
        gpu.queue.submit([encoder.finish()]);
    }
}

/// The device's module of a kernel's `source`, built against the WGSL library
/// ([`crate::shader`]) and handed over as naga IR. The library and every kernel are ours and
/// composed by the tests, so a failure here is a bug in them, never a user's input.
fn shader_module(gpu: &Gpu, label: &str, source: &str) -> wgpu::ShaderModule {
    let module = crate::shader::compose(label, source)
        .unwrap_or_else(|e| panic!("WGSL kernel {label} does not compose: {e}"));
    gpu.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
        })
}

/// The workgroup grid (x, y) for `items` work items: x·y·WORKGROUP ≥ items, x ≤ 65,535.
pub fn grid(items: u32) -> (u32, u32) {
    groups_grid(items.div_ceil(WORKGROUP))
}

/// The grid (x, y) of `groups` workgroups: x·y ≥ groups, x ≤ 65,535.
pub fn groups_grid(groups: u32) -> (u32, u32) {
    if groups <= MAX_GROUPS {
        (groups.max(1), 1)
    } else {
        (MAX_GROUPS, groups.div_ceil(MAX_GROUPS))
    }
}

/// A storage buffer that kernels write dispatch arguments into and dispatches read them
/// from (`count` sets of x, y, z).
pub fn indirect_args(gpu: &Gpu, label: &str, count: usize) -> wgpu::Buffer {
    gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (12 * count).max(16) as u64,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::INDIRECT
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A storage buffer holding `data` (at least 16 bytes: WebGPU has no empty bindings).
pub fn storage<T: Pod>(gpu: &Gpu, label: &str, data: &[T]) -> Result<wgpu::Buffer, GpuError> {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    check_size(gpu, label, bytes.len() as u64)?;
    let mut padded;
    // An empty array still binds one element (a model without anchors, say): the binding's
    // minimum size is its element's size.
    let least = std::mem::size_of::<T>().max(16);
    let contents = if bytes.len() < least {
        padded = bytes.to_vec();
        padded.resize(least, 0);
        &padded[..]
    } else {
        bytes
    };
    Ok(gpu
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
        }))
}

/// A zeroed storage buffer of `count` elements of `T`.
pub fn zeroed<T: Pod>(gpu: &Gpu, label: &str, count: usize) -> Result<wgpu::Buffer, GpuError> {
    let size =
        ((count * std::mem::size_of::<T>()) as u64).max(std::mem::size_of::<T>().max(16) as u64);
    check_size(gpu, label, size)?;
    Ok(gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    }))
}

/// A uniform buffer holding `value`.
pub fn uniform<T: Pod>(gpu: &Gpu, label: &str, value: &T) -> wgpu::Buffer {
    gpu.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(value),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        })
}

fn check_size(gpu: &Gpu, label: &str, bytes: u64) -> Result<(), GpuError> {
    let limit = gpu
        .limits
        .max_storage_buffer_binding_size
        .min(gpu.limits.max_buffer_size);
    if bytes > limit {
        return Err(GpuError::TooLarge {
            what: label.to_string(),
            needed: bytes,
            limit,
            adapter: gpu.info.name.clone(),
        });
    }
    Ok(())
}

/// Reads the first `count` elements of `buffer` back to the host (waits for the queue).
pub fn read<T: Pod>(gpu: &Gpu, buffer: &wgpu::Buffer, count: usize) -> Result<Vec<T>, GpuError> {
    let size = (count * std::mem::size_of::<T>()) as u64;
    if size == 0 {
        return Ok(Vec::new());
    }
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    gpu.queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let view = staging
        .get_mapped_range(..)
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let out = bytemuck::cast_slice::<u8, T>(&view).to_vec();
    drop(view);
    staging.unmap();
    Ok(out)
}
