//! The windowed viewer: the same renderer and passes as the headless path, plus a copy
//! of the shown image to a swapchain, the report's keys (§2.3.4), console lines and
//! per-pass timings in the title; an on-screen panel (F1), a split screen of two modes
//! (F2) and screenshots (F12).

pub mod controls;
mod frame;
mod overlay;
pub mod panel;
pub mod screenshot;
pub mod split;
pub mod state;
pub use state::VIEWER_HISTORY;

use std::ffi::CStr;
use std::path::PathBuf;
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
use self::overlay::EguiOverlay;
use self::panel::{Panel, PassTimes};
use self::split::Split;
use self::state::{Key, ViewerState};
use crate::error::{Error, Result};
use crate::scene::{Camera, Scene};
use crate::settings::{Mode, Settings};
use crate::vk::swapchain::{Surface, Swapchain};
use crate::vk::{Device, DeviceOptions, Semaphore};
use crate::{Renderer, RendererOptions};

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    pub width: u32,
    pub height: u32,
    /// Print a line after every presented frame (for tests that wait for a frame).
    pub log_frames: bool,
    /// Print every pass's GPU time once a second.
    pub log_timings: bool,
    /// Start with the panel shown.
    pub panel: bool,
    /// Start with the split screen on, this mode on the right.
    pub split: Option<Mode>,
    /// Where screenshots go.
    pub screenshot_dir: PathBuf,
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
        last_camera: scene.camera,
        scene,
        panel_shown: options.panel,
        options,
        egui: None,
        panel: Panel::default(),
        times: PassTimes::default(),
        right_times: PassTimes::default(),
        rest_frames: 0,
        producible: None,
        panel_error: None,
        reported: (None, None),
        dragging_divider: false,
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
    if let Some(device) = &device {
        // Nothing may still use what is dropped next (the panel's objects included).
        device.wait_idle()?;
    }
    // Renderers, panel, swapchain and surface go before the device.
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

/// The GPU side of the viewer. Field order is drop order: renderers and the panel's
/// framebuffers before the swapchain (its views), that before the surface, all before
/// the device.
struct Gpu {
    split: Option<Split>,
    renderer: Renderer,
    overlay: EguiOverlay,
    acquire: Vec<Semaphore>,
    swapchain: Swapchain,
    surface: Surface,
    device: Arc<Device>,
}

/// egui's context and its view of the window's events.
struct EguiInput {
    ctx: egui::Context,
    winit: egui_winit::State,
}

struct App {
    scene: Scene,
    state: ViewerState,
    controls: CameraControl,
    options: ViewerOptions,
    egui: Option<EguiInput>,
    panel: Panel,
    panel_shown: bool,
    /// Smoothed GPU times of the frame (the left half's in a split screen) and of the
    /// right half.
    times: PassTimes,
    right_times: PassTimes,
    /// Frames since the camera or the settings last changed (the accumulation's
    /// progress).
    rest_frames: u64,
    last_camera: Camera,
    /// Which outputs the settings (by their text) produce, worked out once per change.
    producible: Option<(String, Vec<bool>)>,
    /// The last change the panel asked for and the settings refused.
    panel_error: Option<String>,
    /// The panel's and the split screen's last reported rectangles, in pixels.
    reported: (Option<[i32; 4]>, Option<[i32; 4]>),
    dragging_divider: bool,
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
        let views: Vec<_> = swapchain.views.iter().map(|v| v.raw).collect();
        let overlay =
            EguiOverlay::new(&device, swapchain.format, &views, swapchain.extent, renderer.frames_in_flight())?;
        let ctx = egui::Context::default();
        // No shadows: the panel covers exactly its rectangle (the tests compare the rest
        // of the window with a headless render).
        ctx.all_styles_mut(|style| {
            style.visuals.window_shadow = egui::Shadow::NONE;
            style.visuals.popup_shadow = egui::Shadow::NONE;
        });
        let max_texture = device.properties.limits.max_image_dimension2_d as usize;
        let winit = egui_winit::State::new(ctx.clone(), egui::ViewportId::ROOT, &window, None, None, Some(max_texture));
        self.egui = Some(EguiInput { ctx, winit });
        println!("[ssdo] viewer on {} ({}x{})", device.description, swapchain.extent.width, swapchain.extent.height);
        self.print_state();
        let split = match self.options.split {
            Some(mode) => Some(Split::new(
                &device,
                &self.scene,
                &self.state.settings,
                mode,
                (swapchain.extent.width, swapchain.extent.height),
                renderer.frames_in_flight(),
            )?),
            None => None,
        };
        self.gpu = Some(Gpu { split, renderer, overlay, acquire, swapchain, surface, device });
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
        let extent = gpu.swapchain.extent;
        gpu.renderer.resize(extent.width, extent.height)?;
        if let Some(split) = gpu.split.as_mut() {
            split.renderer.finish()?;
            split.renderer.resize(extent.width, extent.height)?;
        }
        let views: Vec<_> = gpu.swapchain.views.iter().map(|v| v.raw).collect();
        gpu.overlay.resize(&views, extent)?;
        self.needs_recreate = false;
        Ok(())
    }

    fn key(&mut self, key: Key) -> Result<()> {
        let scene = &self.scene;
        let producible = |s: &Settings| crate::render::plan_for_scene(scene, s).is_ok();
        let changed = self.state.press(key, &producible);
        if changed || key == Key::Space {
            self.print_state();
        }
        if changed {
            self.apply_settings()?;
        }
        Ok(())
    }

    /// Renders with the state's settings from the next frame on (both halves of a split
    /// screen): a record-time change rebuilds nothing.
    fn apply_settings(&mut self) -> Result<()> {
        self.rest_frames = 0;
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        let mut s = self.state.settings.clone();
        s.main_rotation = gpu.renderer.settings().main_rotation;
        gpu.renderer.set_settings(&s)?;
        if let Some(split) = gpu.split.as_mut() {
            split.renderer.set_settings(&split::settings_for(&s, split.mode, &self.scene))?;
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
        // egui sees every event; what it takes (a click on the panel, typing into one of
        // its fields) goes no further while the panel is shown.
        let taken = match (self.egui.as_mut(), self.window.as_ref()) {
            (Some(e), Some(w)) => e.winit.on_window_event(w, &event).consumed && self.panel_shown,
            _ => false,
        };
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
            WindowEvent::KeyboardInput { .. } if taken => Ok(()),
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
                } else {
                    match &event.logical_key {
                        WinitKey::Named(NamedKey::F1 | NamedKey::Tab) => {
                            self.toggle_panel();
                            Ok(())
                        }
                        WinitKey::Named(NamedKey::F2) => {
                            let right = self.gpu.as_ref().is_none_or(|g| g.split.is_none());
                            self.set_split(right.then(|| panel::default_comparison(self.state.settings.mode)))
                        }
                        WinitKey::Named(NamedKey::F12) => self.screenshot(),
                        key => match map_key(key) {
                            Some(k) => self.key(k),
                            None => Ok(()),
                        },
                    }
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                let pressed = state == ElementState::Pressed;
                if !pressed {
                    self.dragging = false;
                    self.dragging_divider = false;
                } else if !taken {
                    // A press on the split screen's divider drags it; anywhere else orbits.
                    self.dragging_divider = self.near_divider();
                    self.dragging = !self.dragging_divider;
                }
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if self.dragging_divider {
                    self.drag_divider(position.x);
                } else if let (true, Some((x, y))) = (self.dragging, self.cursor) {
                    self.controls.orbit((position.x - x) as f32, (position.y - y) as f32);
                }
                self.cursor = Some((position.x, position.y));
                Ok(())
            }
            WindowEvent::MouseWheel { .. } if taken => Ok(()),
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
