//! The windowed viewer: the same renderer and passes as the headless path, plus a copy
//! of the shown image to a swapchain, the report's keys (§2.3.4), console lines and
//! per-pass timings in the title.

pub mod controls;
pub mod state;
pub use state::VIEWER_HISTORY;

use std::ffi::CStr;
use std::sync::Arc;
use std::time::Instant;

use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key as WinitKey, NamedKey};
use winit::window::{Window, WindowId};

use self::controls::CameraControl;
use self::state::{Key, ViewerState};
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::swapchain::{Acquired, Surface, Swapchain, ACQUIRE_WAIT_STAGE};
use crate::vk::{Device, DeviceOptions, Semaphore};
use crate::{Renderer, RendererOptions};

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    pub width: u32,
    pub height: u32,
    /// Print a line after every presented frame (for tests that wait for a frame).
    pub log_frames: bool,
}

/// True when a window system is reachable (X11 or Wayland).
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Opens the window and runs until it is closed.
pub fn run(scene: Scene, settings: Settings, options: ViewerOptions) -> Result<()> {
    let event_loop = EventLoop::new().map_err(|e| Error::NoDevice(format!("cannot open the window system: {e}")))?;
    let light_count = scene.lights.len();
    let (lo, hi) = scene.bounds();
    let mut app = App {
        controls: CameraControl::new(scene.camera, (hi - lo).length()),
        state: ViewerState::new(settings, light_count, scene.auto_radius()),
        scene,
        options,
        window: None,
        gpu: None,
        error: None,
        dragging: false,
        cursor: None,
        last_title: Instant::now(),
        last_frame: Instant::now(),
        angle: 0.0,
        frames: 0,
        minimized: false,
        needs_recreate: false,
    };
    event_loop.run_app(&mut app).map_err(|e| Error::NoDevice(format!("window event loop: {e}")))?;
    let device = app.gpu.as_ref().map(|g| g.device.clone());
    // Renderer, swapchain and surface go before the device.
    drop(app.gpu.take());
    drop(app.window.take());
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if let Some(device) = device {
        device.wait_idle()?;
        device.check_validation()?;
    }
    Ok(())
}

/// The GPU side of the viewer. Field order is drop order: renderer and swapchain
/// before the surface, all before the device.
struct Gpu {
    renderer: Renderer,
    acquire: Vec<Semaphore>,
    swapchain: Swapchain,
    surface: Surface,
    device: Arc<Device>,
}

struct App {
    scene: Scene,
    state: ViewerState,
    controls: CameraControl,
    options: ViewerOptions,
    window: Option<Arc<Window>>,
    gpu: Option<Gpu>,
    error: Option<Error>,
    dragging: bool,
    cursor: Option<(f64, f64)>,
    last_title: Instant,
    last_frame: Instant,
    angle: f32,
    frames: u64,
    minimized: bool,
    needs_recreate: bool,
}

impl App {
    fn print_state(&self) {
        for line in self.state.console() {
            println!("{line}");
        }
    }

    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let attributes = Window::default_attributes()
            .with_title("ssdo")
            .with_inner_size(PhysicalSize::new(self.options.width, self.options.height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| Error::NoDevice(format!("cannot create a window: {e}")))?,
        );
        let display = window.display_handle().map_err(|e| Error::NoDevice(format!("display handle: {e}")))?.as_raw();
        let handle = window.window_handle().map_err(|e| Error::NoDevice(format!("window handle: {e}")))?.as_raw();
        let extensions = ash_window::enumerate_required_extensions(display)
            .map_err(|result| Error::Vk { call: "enumerate_required_extensions", result })?;
        // SAFETY: ash-window returns pointers to static, NUL-terminated extension names.
        let extensions: Vec<&'static CStr> = extensions.iter().map(|p| unsafe { CStr::from_ptr(*p) }).collect();
        let device = Device::new(&DeviceOptions {
            validation: crate::vk::validation_requested(),
            instance_extensions: extensions,
            swapchain: true,
        })?;
        // SAFETY: the window outlives the surface (Gpu drops before the window).
        let surface = unsafe { Surface::new(&device, display, handle)? };
        let size = window.inner_size();
        let swapchain = Swapchain::new(&device, &surface, size.width.max(1), size.height.max(1), None)?;
        // The present pass ends each frame with the copy to the swapchain image.
        let options =
            RendererOptions { frames_in_flight: 2, present: true, reuse_at_rest: true, ..RendererOptions::default() };
        let renderer = Renderer::new(
            device.clone(),
            &self.scene,
            &self.state.settings,
            swapchain.extent.width,
            swapchain.extent.height,
            options,
        )?;
        let acquire = (0..renderer.frames_in_flight())
            .map(|i| Semaphore::new(&device, &format!("acquire {i}")))
            .collect::<Result<Vec<_>>>()?;
        println!("[ssdo] viewer on {} ({}x{})", device.description, swapchain.extent.width, swapchain.extent.height);
        self.print_state();
        self.gpu = Some(Gpu { renderer, acquire, swapchain, surface, device });
        self.window = Some(window);
        Ok(())
    }

    fn recreate(&mut self) -> Result<()> {
        let (Some(gpu), Some(window)) = (self.gpu.as_mut(), self.window.as_ref()) else { return Ok(()) };
        let size = window.inner_size();
        if size.width == 0 || size.height == 0 {
            self.minimized = true;
            return Ok(());
        }
        gpu.renderer.finish()?;
        gpu.device.wait_idle()?;
        let swapchain = Swapchain::new(&gpu.device, &gpu.surface, size.width, size.height, Some(&gpu.swapchain))?;
        gpu.swapchain = swapchain;
        gpu.renderer.resize(gpu.swapchain.extent.width, gpu.swapchain.extent.height)?;
        self.needs_recreate = false;
        Ok(())
    }

    fn draw(&mut self) -> Result<()> {
        if self.minimized {
            return Ok(());
        }
        if self.needs_recreate {
            self.recreate()?;
            if self.minimized {
                return Ok(());
            }
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32();
        self.last_frame = now;
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        if self.state.rotate {
            // 30 degrees per second of wall time.
            self.angle = (self.angle + 30.0 * dt) % 360.0;
            gpu.renderer.set_main_rotation(self.state.settings.main_rotation + self.angle);
        }
        gpu.renderer.set_camera(self.controls.camera());
        let slot = gpu.renderer.wait_next_slot()?;
        let index = match gpu.swapchain.acquire(gpu.acquire[slot].raw)? {
            Acquired::Image(i) => i,
            Acquired::OutOfDate => {
                self.needs_recreate = true;
                return Ok(());
            }
        };
        let swap_image = gpu.swapchain.images[index as usize];
        let extent = gpu.swapchain.extent;
        let state = &mut gpu.swapchain.states[index as usize];
        let rendered = gpu.swapchain.rendered[index as usize].raw;
        gpu.renderer.submit_frame(
            &[(gpu.acquire[slot].raw, ACQUIRE_WAIT_STAGE)],
            &[rendered],
            Some((swap_image, extent, state)),
        )?;
        if !gpu.swapchain.present(index)? {
            self.needs_recreate = true;
        }
        self.frames += 1;
        if self.options.log_frames {
            println!("[ssdo] frame {} presented", self.frames);
        }
        if self.last_title.elapsed().as_secs_f32() >= 1.0 {
            self.last_title = Instant::now();
            if let (Some(t), Some(w)) = (gpu.renderer.last_timings(), self.window.as_ref()) {
                let mut passes = t.passes.clone();
                passes.sort_by(|a, b| b.1.total_cmp(&a.1));
                let top: Vec<String> = passes.iter().take(3).map(|(n, ms)| format!("{n} {ms:.1}")).collect();
                w.set_title(&format!("ssdo - {:.1} ms/frame - {}", t.frame_ms, top.join(", ")));
            }
        }
        Ok(())
    }

    fn key(&mut self, key: Key) -> Result<()> {
        let scene = &self.scene;
        let producible = |s: &Settings| crate::render::plan_for_scene(scene, s).is_ok();
        let changed = self.state.press(key, &producible);
        if changed || key == Key::Space {
            self.print_state();
        }
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        if changed {
            let mut s = self.state.settings.clone();
            s.main_rotation = gpu.renderer.settings().main_rotation;
            gpu.renderer.set_settings(&s)?;
        }
        Ok(())
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        eprintln!("error: {e}");
        self.error = Some(e);
        event_loop.exit();
    }
}

/// The viewer's key for a winit key, if any.
fn map_key(key: &WinitKey) -> Option<Key> {
    Some(match key {
        WinitKey::Named(NamedKey::ArrowLeft) => Key::Left,
        WinitKey::Named(NamedKey::ArrowRight) => Key::Right,
        WinitKey::Named(NamedKey::Space) => Key::Space,
        WinitKey::Character(c) => match c.to_lowercase().as_str() {
            "x" => Key::X,
            "o" => Key::O,
            "g" => Key::G,
            "r" => Key::R,
            "t" => Key::T,
            "[" => Key::FewerSamples,
            "]" => Key::MoreSamples,
            "-" => Key::SmallerRadius,
            "=" | "+" => Key::LargerRadius,
            d if d.len() == 1 && d.as_bytes()[0].is_ascii_digit() => Key::Digit(d.as_bytes()[0] - b'0'),
            _ => return None,
        },
        _ => return None,
    })
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            if let Err(e) = self.init(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => {
                self.minimized = size.width == 0 || size.height == 0;
                self.needs_recreate = true;
                Ok(())
            }
            WindowEvent::RedrawRequested => self.draw(),
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && event.logical_key == WinitKey::Named(NamedKey::Escape) =>
            {
                event_loop.exit();
                Ok(())
            }
            // A synthetic press is winit's report, on focus in, of a key already down: the
            // press was handled when it happened (handled again, a toggle would undo itself).
            WindowEvent::KeyboardInput { event, is_synthetic, .. }
                if event.state == ElementState::Pressed && !is_synthetic =>
            {
                let fly = match &event.logical_key {
                    WinitKey::Character(c) => match c.to_lowercase().as_str() {
                        "w" => Some((1.0, 0.0, 0.0)),
                        "s" => Some((-1.0, 0.0, 0.0)),
                        "d" => Some((0.0, 1.0, 0.0)),
                        "a" => Some((0.0, -1.0, 0.0)),
                        "e" => Some((0.0, 0.0, 1.0)),
                        "q" => Some((0.0, 0.0, -1.0)),
                        _ => None,
                    },
                    _ => None,
                };
                if let Some((f, r, u)) = fly {
                    self.controls.fly(f, r, u);
                    Ok(())
                } else if event.repeat {
                    Ok(())
                } else if let Some(k) = map_key(&event.logical_key) {
                    self.key(k)
                } else {
                    Ok(())
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                self.dragging = state == ElementState::Pressed;
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (self.dragging, self.cursor) {
                    self.controls.orbit((position.x - x) as f32, (position.y - y) as f32);
                }
                self.cursor = Some((position.x, position.y));
                Ok(())
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                self.controls.zoom(lines);
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }
}
