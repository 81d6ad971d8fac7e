//! GPU capability tiers, kept in one place: WebGPU where an adapter exists, WebGL2 otherwise.
//!
//! `Backends::all()` is not enough: it picks WebGPU whenever `navigator.gpu` exists, even when
//! no adapter can be had. So WebGPU is tried explicitly first, and a failure at any step falls
//! back to WebGL2 on a fresh canvas.

use web_sys::HtmlCanvasElement;

use super::dom;

/// The two rendering tiers. WebGL2 is the baseline; WebGPU is the upgrade.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tier {
    WebGpu,
    WebGl2,
}

impl Tier {
    pub fn name(self) -> &'static str {
        match self {
            Tier::WebGpu => "webgpu",
            Tier::WebGl2 => "webgl2",
        }
    }
}

/// A started GPU: the instance, surface and device stay alive for the page's lifetime
/// (dropping the device blanks a WebGPU canvas).
pub struct Gpu {
    pub tier: Tier,
    pub canvas: HtmlCanvasElement,
    #[allow(dead_code)]
    pub instance: wgpu::Instance,
    pub surface: wgpu::Surface<'static>,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

/// Starts the best tier available, or the one forced by `?backend=webgl2|webgpu`.
pub async fn start(canvas: HtmlCanvasElement, forced: Option<Tier>) -> Result<Gpu, String> {
    let mut canvas = canvas;
    let mut webgpu_failure = None;
    if forced != Some(Tier::WebGl2) {
        match try_webgpu(&canvas).await {
            Ok(gpu) => return Ok(gpu),
            Err((touched_canvas, why)) => {
                if touched_canvas {
                    canvas = dom::fresh_canvas(&canvas)?;
                }
                webgpu_failure = Some(why);
            }
        }
        if forced == Some(Tier::WebGpu) {
            return Err(format!(
                "WebGPU was asked for but is not available: {}",
                webgpu_failure.unwrap_or_default()
            ));
        }
    }
    try_webgl2(canvas).await.map_err(|why| {
        format!(
            "This browser can show the 3D view with neither WebGPU ({}) nor WebGL2 ({why}). \
             Try a current Chrome, Edge, Firefox or Safari with hardware acceleration on.",
            webgpu_failure.unwrap_or_else(|| "not tried".into())
        )
    })
}

fn descriptor(backends: wgpu::Backends) -> wgpu::InstanceDescriptor {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    desc
}

/// Err carries whether the canvas was already given a WebGPU context.
async fn try_webgpu(canvas: &HtmlCanvasElement) -> Result<Gpu, (bool, String)> {
    if !wgpu::util::is_browser_webgpu_supported().await {
        return Err((false, "navigator.gpu has no adapter".into()));
    }
    let instance = wgpu::Instance::new(descriptor(wgpu::Backends::BROWSER_WEBGPU));
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions::default())
        .await
        .map_err(|e| (false, format!("no WebGPU adapter: {e}")))?;
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
        .map_err(|e| (true, format!("no WebGPU surface: {e}")))?;
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("interdreamer"),
            required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                .using_resolution(adapter.limits()),
            ..Default::default()
        })
        .await
        .map_err(|e| (true, format!("no WebGPU device: {e}")))?;
    Ok(Gpu {
        tier: Tier::WebGpu,
        canvas: canvas.clone(),
        instance,
        surface,
        adapter,
        device,
        queue,
    })
}

async fn try_webgl2(canvas: HtmlCanvasElement) -> Result<Gpu, String> {
    let instance = wgpu::Instance::new(descriptor(wgpu::Backends::GL));
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
        .map_err(|e| format!("no WebGL2 context: {e}"))?;
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        })
        .await
        .map_err(|e| format!("no WebGL2 adapter: {e}"))?;
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("interdreamer"),
            required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                .using_resolution(adapter.limits()),
            ..Default::default()
        })
        .await
        .map_err(|e| format!("no WebGL2 device: {e}"))?;
    Ok(Gpu {
        tier: Tier::WebGl2,
        canvas,
        instance,
        surface,
        adapter,
        device,
        queue,
    })
}
