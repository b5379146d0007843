//! The headless wgpu context: picks an adapter (high-performance first, `--adapter`
//! substring and `--backend` filters), falls back to Mesa's llvmpipe behind EGL/GL when
//! no Vulkan driver exists, and opens a device with explicitly requested limits.
//!
//! Invariant: the program opens one device per command and uses it from one thread only
//! (worker threads receive bytes, never wgpu handles). The GL backend guards its EGL
//! context with a lock that gives up after a few seconds of waiting (wgpu-hal's GLES
//! backend), so two threads driving GL devices at once could fail under load; tests that
//! open devices in parallel hold `tests/common`'s GPU lease instead.

use std::fmt;

/// Which wgpu backend to use (`--backend`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    Vulkan,
    Metal,
    Dx12,
    Gl,
}

impl BackendChoice {
    fn backends(self) -> wgpu::Backends {
        match self {
            BackendChoice::Vulkan => wgpu::Backends::VULKAN,
            BackendChoice::Metal => wgpu::Backends::METAL,
            BackendChoice::Dx12 => wgpu::Backends::DX12,
            BackendChoice::Gl => wgpu::Backends::GL,
        }
    }
}

/// How to choose the adapter.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Only adapters of this backend.
    pub backend: Option<BackendChoice>,
    /// Only adapters whose name contains this (case-insensitive).
    pub adapter: Option<String>,
}

/// Why no device could be opened.
#[derive(Debug)]
pub enum GpuError {
    /// No adapter at all on the requested backends.
    NoAdapter { backend: Option<BackendChoice> },
    /// `--adapter NAME` matched none of the adapters found.
    UnknownAdapter { name: String, found: Vec<String> },
    /// The adapter refused the device request.
    Device(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoAdapter { backend: Some(b) } => write!(
                f,
                "no GPU adapter found on the {b:?} backend; drop --backend, or install a driver \
                 (on headless Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
            ),
            GpuError::NoAdapter { backend: None } => write!(
                f,
                "no GPU adapter found; install a GPU driver, or on headless Debian/Ubuntu \
                 Mesa's software drivers: apt-get install mesa-vulkan-drivers libegl-mesa0 libgl1-mesa-dri"
            ),
            GpuError::UnknownAdapter { name, found } => write!(
                f,
                "no adapter matches --adapter {name:?}; adapters found: {}",
                if found.is_empty() { "none".to_string() } else { found.join("; ") }
            ),
            GpuError::Device(e) => write!(f, "the adapter refused to open a device: {e}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// An open device with what the rest of the program needs to know about it.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The limits the device was opened with (what the program may use).
    pub limits: wgpu::Limits,
    /// A remark for the user about the adapter choice (e.g. the GL fallback), if any.
    pub note: Option<String>,
}

/// "llvmpipe (LLVM 15.0.6, 256 bits) [Vulkan, Cpu]".
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} [{:?}, {:?}]", info.name, info.backend, info.device_type)
}

/// Lower is preferred: real GPUs before software ones, native APIs before GL.
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let ty = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let backend = u8::from(info.backend == wgpu::Backend::Gl);
    (ty, backend)
}

impl Gpu {
    /// Opens the preferred adapter under `opts`.
    pub fn new(opts: &GpuOptions) -> Result<Gpu, GpuError> {
        pollster::block_on(Self::new_async(opts))
    }

    async fn new_async(opts: &GpuOptions) -> Result<Gpu, GpuError> {
        let backends = opts
            .backend
            .map(BackendChoice::backends)
            .unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12 | wgpu::Backends::GL);
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        // No validation of indirect dispatch arguments: wgpu would add a validation
        // dispatch before every indirect one (the Jacobi loop has 3 per iteration, most of
        // them empty after convergence). The arguments are written by our own shaders:
        // 0, 1 or the particle workgroups, which `check_particles` keeps within the limits.
        desc.flags.remove(wgpu::InstanceFlags::VALIDATION_INDIRECT_CALL);
        let instance = wgpu::Instance::new(desc);
        let mut adapters = instance.enumerate_adapters(backends).await;
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter { backend: opts.backend });
        }
        if let Some(name) = &opts.adapter {
            let needle = name.to_lowercase();
            let found: Vec<String> = adapters.iter().map(|a| describe(&a.get_info())).collect();
            adapters.retain(|a| a.get_info().name.to_lowercase().contains(&needle));
            if adapters.is_empty() {
                return Err(GpuError::UnknownAdapter { name: name.clone(), found });
            }
        }
        adapters.sort_by_key(|a| rank(&a.get_info()));
        let has_native = adapters.iter().any(|a| a.get_info().backend != wgpu::Backend::Gl);
        let adapter = adapters.swap_remove(0);
        let info = adapter.get_info();
        let note = (info.backend == wgpu::Backend::Gl && !has_native && opts.backend.is_none()).then(|| {
            "using the OpenGL (EGL) backend because no Vulkan driver was found; it runs every \
             command, on a CPU-only machine about as fast as Vulkan's lavapipe \
             (mesa-vulkan-drivers)"
                .to_string()
        });
        let limits = required_limits(&adapter.limits());
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("iisph"),
                required_features: features,
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu { device, queue, info, limits, note })
    }

    /// The adapter, as one line for logs and run.json.
    pub fn adapter_description(&self) -> String {
        describe(&self.info)
    }

    /// Waits until all submitted work has finished.
    pub fn wait(&self) {
        // An error here means a lost device; the next map or submit reports it.
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}

/// WebGPU's default limits (8 storage buffers per stage, 256-invocation workgroups),
/// raised only where large particle counts and frames need it; the adapter's own limits
/// where it cannot meet the defaults (some GL drivers).
fn required_limits(adapter: &wgpu::Limits) -> wgpu::Limits {
    let mut limits = wgpu::Limits {
        max_storage_buffer_binding_size: adapter.max_storage_buffer_binding_size,
        max_buffer_size: adapter.max_buffer_size,
        max_texture_dimension_2d: adapter.max_texture_dimension_2d,
        ..wgpu::Limits::default()
    };
    if !limits.check_limits(adapter) {
        limits = adapter.clone();
    }
    limits
}
