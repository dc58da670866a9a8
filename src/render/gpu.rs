//! Headless adapter selection: a real GPU when there is one, Mesa's lavapipe (Vulkan on the CPU) or llvmpipe (GL on
//! the CPU) otherwise, with no display and no window.

use super::RenderError;

/// The device the renderer draws with, and what it is.
pub struct Gpu {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter chosen.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Name, backend and type of the adapter.
    pub info: wgpu::AdapterInfo,
}

/// The packages that give a machine without a GPU a software adapter (Debian and Ubuntu names).
pub const SOFTWARE_ADAPTER_PACKAGES: &str = "mesa-vulkan-drivers libvulkan1";

/// The backends to try: `WGPU_BACKEND` (`vulkan`, `gl`) when set, else Vulkan and GL.
pub fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL)
}

impl Gpu {
    /// Opens an adapter without a surface. Backends come from [`backends`];
    /// `WGPU_FORCE_FALLBACK_ADAPTER=1` picks the CPU adapter on a machine that also has a GPU.
    pub fn headless() -> Result<Gpu, RenderError> {
        let backends = backends();
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        Gpu::open(wgpu::Instance::new(desc), backends, None, "shipland")
    }

    /// Opens an adapter and its device on `instance` (made for `backends`), able to present to `surface` when one is
    /// given (the desktop app's window), with the limits of WebGL2 raised to the adapter's resolution limits.
    /// `WGPU_FORCE_FALLBACK_ADAPTER=1` picks the CPU adapter on a machine that also has a GPU.
    pub fn open(
        instance: wgpu::Instance,
        backends: wgpu::Backends,
        surface: Option<&wgpu::Surface<'_>>,
        label: &str,
    ) -> Result<Gpu, RenderError> {
        let force_fallback = std::env::var("WGPU_FORCE_FALLBACK_ADAPTER").is_ok_and(|v| v == "1");
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::None,
            force_fallback_adapter: force_fallback,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter {
            backends: format!("{backends:?}"),
            detail: e.to_string(),
        })?;
        let info = adapter.get_info();
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some(label),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device(format!("{} ({:?}): {e}", info.name, info.backend)))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
            info,
        })
    }

    /// One line naming the adapter: `llvmpipe (LLVM 15.0.6, 256 bits), Vulkan, Cpu`.
    pub fn describe(&self) -> String {
        format!(
            "{}, {:?}, {:?}{}",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            if self.info.driver_info.is_empty() {
                String::new()
            } else {
                format!(" ({})", self.info.driver_info)
            }
        )
    }

    /// The largest texture side this device accepts.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}
