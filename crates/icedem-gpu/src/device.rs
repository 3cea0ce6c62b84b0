//! Finding a usable GPU: the adapter, the device and the limits the kernels rely on.
//!
//! The backend asks for nothing beyond WebGPU's defaults except compute shaders, indirect
//! dispatch and more storage buffers per kernel (with storage bindings as large as the
//! adapter offers), so any Vulkan, Metal or DX12 driver can run it, lavapipe (software
//! Vulkan) included. What a use of the GPU needs ([`Needs`]) is checked against each adapter
//! before any resource is made: an adapter without it is passed over, and when none has it
//! the error names what each one lacks ([`choose_adapter`]), instead of wgpu's validation
//! panic at the first resource that needs it (the GL backend, say, has no texture view
//! formats and 16 storage buffers per stage). The viewer's headless renderer chooses its
//! adapter here too, so [`DRIVER_ADVICE`] is the one place that says which driver to install.
//!
//! `WGPU_BACKEND` (e.g. `vulkan`) and `WGPU_ADAPTER_NAME` (part of the adapter's name) narrow
//! the choice as wgpu documents them; the tests set `WGPU_BACKEND=vulkan` so that they never
//! fall back to OpenGL silently.
//!
//! Vulkan instances here ask for no window-system extensions: nothing here draws to a window
//! (the window makes its own instance), and asking for `VK_KHR_wayland_surface` makes Mesa's
//! device-select layer connect to a Wayland display while it lists the GPUs, which without
//! `XDG_RUNTIME_DIR` prints "error: XDG_RUNTIME_DIR is invalid or not set in the
//! environment." twice on stderr.

/// Storage buffers the widest kernel (the integration pass) binds [-]. Vulkan drivers offer
/// 32 (lavapipe) to millions (NVIDIA); WebGPU's default is 8.
pub const STORAGE_BUFFERS_NEEDED: u32 = 24;

/// The advice every "no usable GPU adapter" message gives, here and in the viewer.
pub const DRIVER_ADVICE: &str = "install a Vulkan, Metal or DX12 driver (on Linux without a \
     GPU, the software one: `apt-get install mesa-vulkan-drivers libvulkan1`)";

/// Why no GPU could be used. Every message names what is missing and the fallback.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter has what the backend needs (or none was found).
    #[error("no usable GPU adapter ({0}); {advice}, or run on the CPU with --backend cpu", advice = DRIVER_ADVICE)]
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
    /// Reading results back failed.
    #[error("reading GPU results back failed: {0}")]
    Readback(String),
}

/// What a use of the GPU needs of an adapter: checked before any resource is made.
#[derive(Debug, Clone)]
pub struct Needs {
    /// What the device is for, in words ("the GPU backend", "drawing").
    pub purpose: &'static str,
    /// Capabilities beyond WebGL2's (compute shaders, texture view formats, …).
    pub downlevel: wgpu::DownlevelFlags,
    /// Optional features used.
    pub features: wgpu::Features,
    /// The least limits the adapter must offer.
    pub limits: wgpu::Limits,
}

impl Needs {
    /// What the GPU backend's kernels need: compute shaders, indirect dispatch (the wall
    /// build), WebGPU's default limits and [`STORAGE_BUFFERS_NEEDED`] storage buffers.
    pub fn engine() -> Needs {
        Needs {
            purpose: "the GPU backend",
            downlevel: wgpu::DownlevelFlags::COMPUTE_SHADERS
                | wgpu::DownlevelFlags::INDIRECT_EXECUTION,
            features: wgpu::Features::empty(),
            limits: wgpu::Limits {
                max_storage_buffers_per_shader_stage: STORAGE_BUFFERS_NEEDED,
                ..wgpu::Limits::default()
            },
        }
    }

    /// What `adapter` lacks of these needs, one phrase each (empty: it will do).
    pub fn missing(&self, adapter: &wgpu::Adapter) -> Vec<String> {
        let mut lacks = Vec::new();
        let downlevel = self.downlevel - adapter.get_downlevel_capabilities().flags;
        for (name, _) in downlevel.iter_names() {
            lacks.push(format!("no {}", name.to_lowercase().replace('_', " ")));
        }
        let features = self.features - adapter.features();
        for (name, _) in features.iter_names() {
            lacks.push(format!("no feature {name}"));
        }
        self.limits
            .check_limits_with_fail_fn(&adapter.limits(), false, |name, needed, offered| {
                lacks.push(format!("{name} {offered} (needs {needed})"));
            });
        lacks
    }
}

/// An adapter in words: `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)`.
pub fn describe_adapter(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?})", info.name, info.backend)
}

/// The adapter that best serves `needs` among those of `backends` (narrowed by
/// `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` where set): hardware before software, Vulkan,
/// Metal and DX12 before GL (which is only looked at when none of them will do). The error
/// says what each adapter lacks, or that none was found.
pub fn choose_adapter(needs: &Needs, backends: wgpu::Backends) -> Result<wgpu::Adapter, String> {
    let backends = wgpu::Backends::from_env().unwrap_or(backends);
    let name = std::env::var("WGPU_ADAPTER_NAME")
        .ok()
        .map(|n| n.to_lowercase());
    let mut refused = Vec::new();
    // GL last, and only when nothing else will do: its instance is slow to make and it is
    // the backend with the least of what we need.
    for group in [backends - wgpu::Backends::GL, backends & wgpu::Backends::GL] {
        if group.is_empty() {
            continue;
        }
        let mut adapters: Vec<wgpu::Adapter> = instances(group)
            .iter()
            .flat_map(|i| pollster::block_on(i.enumerate_adapters(group)))
            .filter(|a| {
                name.as_ref()
                    .is_none_or(|n| a.get_info().name.to_lowercase().contains(n))
            })
            .collect();
        adapters.sort_by_key(|a| rank(&a.get_info()));
        for adapter in adapters {
            let lacks = needs.missing(&adapter);
            if lacks.is_empty() {
                return Ok(adapter);
            }
            refused.push(format!(
                "{} lacks for {}: {}",
                describe_adapter(&adapter.get_info()),
                needs.purpose,
                lacks.join(", ")
            ));
        }
    }
    if refused.is_empty() {
        let names: Vec<String> = (backends & (wgpu::Backends::PRIMARY | wgpu::Backends::GL))
            .difference(wgpu::Backends::BROWSER_WEBGPU)
            .iter_names()
            .map(|(n, _)| n.to_lowercase())
            .collect();
        let env = std::env::var("WGPU_BACKEND").ok();
        let mut why = match (names.is_empty(), env) {
            (true, Some(b)) => format!(
                "WGPU_BACKEND={b:?} names no backend: it takes vulkan, metal, dx12 or gl, \
                 comma-separated"
            ),
            (true, None) => "no backend asked for".to_string(),
            (false, Some(b)) => format!("none found for {} (WGPU_BACKEND={b})", names.join(", ")),
            (false, None) => format!("none found for {}", names.join(", ")),
        };
        if let Some(n) = name {
            why.push_str(&format!(" named like WGPU_ADAPTER_NAME={n}"));
        }
        return Err(why);
    }
    Err(refused.join("; "))
}

/// The order adapters are tried in: by kind (a discrete GPU first, or an integrated one with
/// `WGPU_POWER_PREF=low`, software last), then by backend (GL after the others).
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    use wgpu::DeviceType as T;
    let low_power = wgpu::PowerPreference::from_env() == Some(wgpu::PowerPreference::LowPower);
    let kind = match info.device_type {
        T::DiscreteGpu if low_power => 1,
        T::IntegratedGpu if low_power => 0,
        T::DiscreteGpu => 0,
        T::IntegratedGpu => 1,
        T::VirtualGpu => 2,
        T::Other => 3,
        T::Cpu => 4,
    };
    (kind, u8::from(info.backend == wgpu::Backend::Gl))
}

/// Instances for work without a window, covering `backends`. Vulkan, where Mesa's
/// device-select layer may be installed (Linux and the BSDs), gets an instance without
/// window-system extensions (see the module's docs); the others wgpu's usual one.
fn instances(backends: wgpu::Backends) -> Vec<wgpu::Instance> {
    let flags = wgpu::InstanceFlags::from_build_config().with_env();
    let options = wgpu::BackendOptions::from_env_or_default();
    let mut out = Vec::new();
    let mut rest = backends;
    #[cfg(all(unix, not(target_vendor = "apple"), not(target_os = "android")))]
    if backends.contains(wgpu::Backends::VULKAN) {
        rest -= wgpu::Backends::VULKAN;
        if let Some(i) = vulkan_without_window_system(flags, options.clone()) {
            out.push(i);
        }
    }
    if !rest.is_empty() {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = rest;
        desc.flags = flags;
        desc.backend_options = options;
        out.push(wgpu::Instance::new(desc));
    }
    out
}

/// A Vulkan instance that enables no window-system (Wayland, X11) surface extensions:
/// `None` where Vulkan cannot be loaded.
#[cfg(all(unix, not(target_vendor = "apple"), not(target_os = "android")))]
fn vulkan_without_window_system(
    flags: wgpu::InstanceFlags,
    backend_options: wgpu::BackendOptions,
) -> Option<wgpu::Instance> {
    use wgpu::hal::vulkan;
    const WINDOW_SYSTEMS: [&std::ffi::CStr; 3] = [
        c"VK_KHR_wayland_surface",
        c"VK_KHR_xcb_surface",
        c"VK_KHR_xlib_surface",
    ];
    let desc = wgpu::hal::InstanceDescriptor {
        name: "icedem",
        flags,
        memory_budget_thresholds: wgpu::MemoryBudgetThresholds::default(),
        backend_options,
        telemetry: None,
        display: None,
    };
    let drop_window_systems: Box<vulkan::CreateInstanceCallback> =
        Box::new(|args: vulkan::CreateInstanceCallbackArgs<'_, '_, '_>| {
            args.extensions.retain(|e| !WINDOW_SYSTEMS.contains(e));
        });
    // SAFETY: wgpu-hal asks callbacks not to remove extensions because it assumes that every
    // extension it wants and the driver offers is enabled. The only users of these three are
    // its `create_surface_from_*` functions, which check that the extension is enabled and
    // refuse otherwise; nothing here creates a surface. The hal instance is new and handed to
    // wgpu, which owns it from then on.
    let hal =
        unsafe { vulkan::Instance::init_with_callback(&desc, Some(drop_window_systems)) }.ok()?;
    Some(unsafe { wgpu::Instance::from_hal::<wgpu::hal::api::Vulkan>(hal) })
}

/// Keeps a device's first uncaptured error (a validation error, out of memory, a lost
/// device) instead of wgpu's default handler, which panics on it; the owner turns it into an
/// error at its next check.
#[derive(Clone, Default)]
pub struct ErrorSink(std::sync::Arc<std::sync::Mutex<Option<String>>>);

impl ErrorSink {
    /// A sink installed as `device`'s uncaptured-error handler.
    pub fn install(device: &wgpu::Device) -> ErrorSink {
        let sink = ErrorSink::default();
        let first = sink.0.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            if let Ok(mut first) = first.lock() {
                first.get_or_insert_with(|| e.to_string());
            }
        }));
        sink
    }

    /// The first error since the last call, if any.
    pub fn take(&self) -> Option<String> {
        self.0.lock().ok().and_then(|mut e| e.take())
    }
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
    errors: ErrorSink,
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

    /// Opens the best adapter the environment allows that has what the kernels need.
    pub fn open() -> Result<Gpu, GpuError> {
        Self::open_backends(wgpu::Backends::all())
    }

    /// Opens the best adapter of `backends` (tests: Vulkan only, so that they never fall back
    /// to OpenGL) that has what the kernels need, unless `WGPU_BACKEND` says otherwise.
    pub fn open_backends(backends: wgpu::Backends) -> Result<Gpu, GpuError> {
        let needs = Needs::engine();
        let adapter = choose_adapter(&needs, backends).map_err(GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let offered = adapter.limits();
        // The needs, with the largest storage bindings and buffers the adapter offers (the
        // default 128 MiB binding holds 8 million vec4<f32>).
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: offered.max_storage_buffer_binding_size,
            max_buffer_size: offered.max_buffer_size,
            max_storage_buffers_per_shader_stage: offered
                .max_storage_buffers_per_shader_stage
                .min(1024),
            ..needs.limits
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("icedem"),
            required_features: needs.features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| GpuError::Device {
            adapter: info.name.clone(),
            reason: e.to_string(),
        })?;
        let errors = ErrorSink::install(&device);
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
        match self.errors.take() {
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
