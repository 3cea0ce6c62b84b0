//! Finding a usable GPU: the adapter, the device and the limits the kernels rely on.
//!
//! The backend asks for nothing beyond WebGPU's defaults except larger storage bindings
//! (up to what the adapter offers), so any Vulkan, Metal or DX12 driver can run it, lavapipe
//! (software Vulkan) included. `WGPU_BACKEND` (e.g. `vulkan`) and `WGPU_ADAPTER_NAME` choose
//! the adapter as wgpu documents; the tests set `WGPU_BACKEND=vulkan` so that they never fall
//! back to OpenGL silently.

/// Storage buffers the widest kernel (the integration pass) binds [-]. Vulkan drivers offer
/// 32 (lavapipe) to millions (NVIDIA); WebGPU's default is 8.
pub const STORAGE_BUFFERS_NEEDED: u32 = 24;

/// Why no GPU could be used. Every message names what is missing and the fallback.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter was found.
    #[error(
        "no GPU adapter found ({0}); install a Vulkan, Metal or DX12 driver \
         (on Linux without a GPU: the software driver, Debian package mesa-vulkan-drivers), \
         or run on the CPU with --backend cpu"
    )]
    NoAdapter(String),
    /// The adapter refused the device.
    #[error("the GPU {adapter} refused a device: {reason}; run on the CPU with --backend cpu")]
    Device {
        /// Adapter name.
        adapter: String,
        /// The driver's reason.
        reason: String,
    },
    /// A kernel's buffer is larger than the device allows.
    #[error(
        "{what} needs {needed} bytes in one GPU buffer, but {adapter} allows {limit}; \
         use a smaller model or --backend cpu"
    )]
    TooLarge {
        /// Which buffer.
        what: String,
        /// Bytes needed.
        needed: u64,
        /// The device's limit [bytes].
        limit: u64,
        /// Adapter name.
        adapter: String,
    },
    /// The adapter offers fewer storage buffers per kernel than the integration pass binds.
    #[error(
        "the GPU {adapter} offers {offered} storage buffers per shader stage, the GPU backend \
         needs {needed}; run on the CPU with --backend cpu"
    )]
    Limit {
        /// Adapter name.
        adapter: String,
        /// Buffers offered [-].
        offered: u32,
        /// Buffers needed [-].
        needed: u32,
    },
    /// Reading results back failed.
    #[error("reading GPU results back failed: {0}")]
    Readback(String),
}

/// An open GPU: the device, its queue and what it is.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, driver, backend).
    pub info: wgpu::AdapterInfo,
    /// The limits the device was opened with.
    pub limits: wgpu::Limits,
    /// The first device error not yet reported (out of memory, a lost device): wgpu would
    /// panic on it by default; the engine turns it into an error at its next check.
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl Gpu {
    /// The bytes of every buffer alive on the device, as wgpu's driver layer counts its
    /// allocations (alignment included) [bytes]; `None` where the backend does not count.
    /// Waits for the device first, so that buffers already dropped are freed.
    pub fn buffer_bytes(&self) -> Option<u64> {
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
        let b = self.device.get_internal_counters().hal.buffer_memory.read();
        (b > 0).then_some(b as u64)
    }

    /// Opens the first high-performance adapter the environment allows.
    pub fn open() -> Result<Gpu, GpuError> {
        pollster::block_on(Self::open_async(None))
    }

    /// Opens the first high-performance adapter of `backends` (tests: Vulkan only, so that
    /// they never fall back to OpenGL), unless `WGPU_BACKEND` says otherwise.
    pub fn open_backends(backends: wgpu::Backends) -> Result<Gpu, GpuError> {
        pollster::block_on(Self::open_async(Some(backends)))
    }

    async fn open_async(backends: Option<wgpu::Backends>) -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        if let Some(b) = backends {
            desc.backends = b;
        }
        let instance = wgpu::Instance::new(desc.with_env());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let offered = adapter.limits();
        if offered.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS_NEEDED {
            return Err(GpuError::Limit {
                adapter: info.name.clone(),
                offered: offered.max_storage_buffers_per_shader_stage,
                needed: STORAGE_BUFFERS_NEEDED,
            });
        }
        // The defaults, with the largest storage bindings and buffers the adapter offers
        // (the default 128 MiB binding holds 8 million vec4<f32>).
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: offered.max_storage_buffer_binding_size,
            max_buffer_size: offered.max_buffer_size,
            max_storage_buffers_per_shader_stage: offered
                .max_storage_buffers_per_shader_stage
                .min(1024),
            ..wgpu::Limits::default()
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("icedem"),
                required_features: wgpu::Features::empty(),
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::default(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| GpuError::Device {
                adapter: info.name.clone(),
                reason: e.to_string(),
            })?;
        let errors = std::sync::Arc::new(std::sync::Mutex::new(None));
        let sink = errors.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            if let Ok(mut first) = sink.lock() {
                first.get_or_insert_with(|| e.to_string());
            }
        }));
        Ok(Gpu {
            device,
            queue,
            info,
            limits,
            errors,
        })
    }

    /// The first device error since the last check (out of memory, a lost device), if any.
    pub fn check(&self) -> Result<(), GpuError> {
        let first = self.errors.lock().ok().and_then(|mut e| e.take());
        match first {
            None => Ok(()),
            Some(e) => Err(GpuError::Device {
                adapter: self.info.name.clone(),
                reason: e,
            }),
        }
    }

    /// One line naming the device: `NVIDIA H100 (Vulkan, driver 550.54)`.
    pub fn describe(&self) -> String {
        let driver = if self.info.driver_info.is_empty() {
            String::new()
        } else {
            format!(", {}", self.info.driver_info)
        };
        format!("{} ({:?}{driver})", self.info.name, self.info.backend)
    }

    /// Whether this is a software rasteriser (lavapipe, WARP, SwiftShader).
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }
}
