//! Adapter selection, device creation and the one way to wait for the GPU.

use std::sync::Arc;

/// Why the GPU path cannot be used, or failed.
#[derive(Clone, Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found (backends tried: {backends}). Install a Vulkan driver — on Debian \
         `apt-get install mesa-vulkan-drivers` gives the lavapipe software driver — or use the CPU backend"
    )]
    NoAdapter { backends: String },
    #[error("WGPU_ADAPTER_NAME='{wanted}' matches none of the adapters found: {available}")]
    AdapterNotFound { wanted: String, available: String },
    #[error("the adapter '{adapter}' refused to create a device: {reason}")]
    RequestDevice { adapter: String, reason: String },
    #[error("waiting for the GPU failed (device lost?): {0}")]
    Poll(String),
    #[error("reading results back from the GPU failed: {0}")]
    Readback(String),
    #[error("the GPU rejected a command: {0}")]
    Validation(String),
}

/// A wgpu device and queue with the adapter's full limits. A clone is the same device
/// and queue.
#[derive(Clone)]
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// Set when the device is lost.
    lost: Arc<std::sync::atomic::AtomicBool>,
}

/// What `graspforge info` prints about an adapter.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AdapterReport {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub driver_info: String,
    pub vendor: u32,
    pub device: u32,
    pub limits: LimitsReport,
    pub timestamps: bool,
}

/// The limits that size graspforge's batches.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LimitsReport {
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_storage_buffers_per_shader_stage: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_compute_workgroup_size_x: u32,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_workgroup_storage_size: u32,
}

impl GpuContext {
    /// Picks an adapter and opens a device on it.
    ///
    /// Honours `WGPU_BACKEND` (e.g. `vulkan`, `metal`, `dx12`, `gl`), `WGPU_ADAPTER_NAME`
    /// (a case-insensitive substring of the adapter's name) and `WGPU_POWER_PREF`
    /// (`low` or `high`). Without `WGPU_BACKEND` the primary backends are tried first
    /// and OpenGL only when they offer nothing.
    pub fn new() -> Result<GpuContext, GpuError> {
        let attempts = match wgpu::Backends::from_env() {
            Some(b) => vec![b],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
        };
        pollster::block_on(Self::first_of(attempts))
    }

    /// The process's GPU context: opened on first use (as [`GpuContext::new`]), then
    /// the same device and queue for every evaluator and thumbnailer, so that a
    /// library of many objects opens one device. A failure to open is kept too; a
    /// device that was lost is opened afresh.
    pub fn shared() -> Result<GpuContext, GpuError> {
        static SHARED: std::sync::Mutex<Option<Result<GpuContext, GpuError>>> = std::sync::Mutex::new(None);
        let mut shared = SHARED.lock().unwrap_or_else(|e| e.into_inner());
        if matches!(&*shared, Some(Ok(c)) if c.is_lost()) {
            *shared = None;
        }
        shared.get_or_insert_with(GpuContext::new).clone()
    }

    /// Whether the device was lost (a driver reset, a hung kernel).
    pub fn is_lost(&self) -> bool {
        self.lost.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Devices this process has opened so far.
    pub fn devices_opened() -> usize {
        DEVICES_OPENED.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Like [`GpuContext::new`], but only on the primary backends (Vulkan, Metal, DX12)
    /// unless `WGPU_BACKEND` says otherwise: what the tests use, to keep OpenGL out.
    pub fn new_primary() -> Result<GpuContext, GpuError> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        pollster::block_on(Self::first_of(vec![backends]))
    }

    async fn first_of(attempts: Vec<wgpu::Backends>) -> Result<GpuContext, GpuError> {
        let mut tried = Vec::new();
        for backends in attempts {
            tried.push(format!("{backends:?}"));
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            if let Some(adapter) = pick_adapter(&instance, backends).await? {
                return open(adapter).await;
            }
        }
        Err(GpuError::NoAdapter {
            backends: tried.join(", then "),
        })
    }

    /// Blocks until all submitted work is done.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Poll(e.to_string()))
    }

    /// Copies `size` bytes of `buffer` (which must allow COPY_SRC) back to the host.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        self.map_read(&staging, size)
    }

    /// Waits for the submitted work and copies the first `size` bytes of `staging` (a
    /// MAP_READ buffer the work copied into) to the host.
    pub fn map_read(&self, staging: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let slice = staging.slice(..size);
        let (send, receive) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = send.send(r);
        });
        // The callback runs in whichever thread's poll sees the copy done: with
        // several threads on the device (a library's objects side by side) that can be
        // another's, a moment after this one's poll returns, so this polls again
        // until it has run (for ten seconds at most).
        let begun = std::time::Instant::now();
        let mapped = loop {
            if let Err(e) = self.wait() {
                break Err(e);
            }
            match receive.recv_timeout(std::time::Duration::from_millis(5)) {
                Ok(r) => break r.map_err(|e| GpuError::Readback(e.to_string())),
                Err(_) if begun.elapsed() < std::time::Duration::from_secs(10) => continue,
                Err(_) => break Err(GpuError::Readback("the map callback never ran".into())),
            }
        };
        let data = mapped.and_then(|()| {
            slice
                .get_mapped_range()
                .map(|range| range.to_vec())
                .map_err(|e| GpuError::Readback(e.to_string()))
        });
        // Unmapped whatever happened, so that a persistent buffer can be copied into
        // again.
        staging.unmap();
        data
    }

    /// Runs `f` inside a validation error scope and turns a captured error into [`GpuError`].
    pub fn checked<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(GpuError::Validation(e.to_string())),
            None => Ok(out),
        }
    }

    /// Whether the adapter is a software rasterizer (lavapipe, llvmpipe), which runs on
    /// the CPU's own cores.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// The compute pipeline of `module`'s entry point `main`, its layout derived from
    /// the shader. Inside no error scope: call it within [`GpuContext::checked`].
    pub fn compute_pipeline(&self, label: &str, module: &wgpu::ShaderModule) -> wgpu::ComputePipeline {
        self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: None,
            module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        })
    }

    pub fn report(&self) -> AdapterReport {
        let l = &self.limits;
        AdapterReport {
            name: self.info.name.clone(),
            backend: format!("{:?}", self.info.backend),
            device_type: format!("{:?}", self.info.device_type),
            driver: self.info.driver.clone(),
            driver_info: self.info.driver_info.clone(),
            vendor: self.info.vendor,
            device: self.info.device,
            limits: LimitsReport {
                max_storage_buffer_binding_size: l.max_storage_buffer_binding_size as u64,
                max_buffer_size: l.max_buffer_size,
                max_storage_buffers_per_shader_stage: l.max_storage_buffers_per_shader_stage,
                max_compute_invocations_per_workgroup: l.max_compute_invocations_per_workgroup,
                max_compute_workgroup_size_x: l.max_compute_workgroup_size_x,
                max_compute_workgroups_per_dimension: l.max_compute_workgroups_per_dimension,
                max_compute_workgroup_storage_size: l.max_compute_workgroup_storage_size,
            },
            timestamps: self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY),
        }
    }
}

async fn pick_adapter(instance: &wgpu::Instance, backends: wgpu::Backends) -> Result<Option<wgpu::Adapter>, GpuError> {
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let adapters = instance.enumerate_adapters(backends).await;
        let needle = wanted.to_lowercase();
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return match adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&needle))
        {
            Some(a) => Ok(Some(a)),
            None if names.is_empty() => Ok(None),
            None => Err(GpuError::AdapterNotFound {
                wanted,
                available: names.join(", "),
            }),
        };
    }
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
        ..Default::default()
    };
    Ok(instance.request_adapter(&options).await.ok())
}

static DEVICES_OPENED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

async fn open(adapter: wgpu::Adapter) -> Result<GpuContext, GpuError> {
    let info = adapter.get_info();
    let limits = adapter.limits();
    let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("graspforge"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        })
        .await
        .map_err(|e| GpuError::RequestDevice {
            adapter: info.name.clone(),
            reason: e.to_string(),
        })?;
    DEVICES_OPENED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let lost = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = lost.clone();
    device.set_device_lost_callback(move |_, _| flag.store(true, std::sync::atomic::Ordering::Relaxed));
    Ok(GpuContext {
        adapter,
        device,
        queue,
        info,
        limits,
        lost,
    })
}
