//! Camera controls: orbit by mouse drag, zoom by wheel, fly with WASD/QE.

use glam::Vec3;

use crate::scene::Camera;

/// A camera that orbits its target, zooms and flies, starting from the scene's camera.
#[derive(Clone, Debug)]
pub struct CameraControl {
    initial: Camera,
    target: Vec3,
    distance: f32,
    yaw: f32,
    pitch: f32,
    /// Scene size: sets the fly speed.
    scale: f32,
    moved: bool,
}

/// Pitch stays below the poles, where "up" would be parallel to the view direction.
const MAX_PITCH: f32 = 1.55;

impl CameraControl {
    pub fn new(camera: Camera, scene_size: f32) -> Self {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(1e-6);
        let dir = offset / distance;
        CameraControl {
            initial: camera,
            target: camera.target,
            distance,
            yaw: dir.x.atan2(dir.z),
            pitch: dir.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH),
            scale: scene_size.max(1e-6),
            moved: false,
        }
    }

    /// The camera to render with. Until the user moves it, exactly the scene's camera
    /// (so that the first frame matches a headless render of the scene).
    pub fn camera(&self) -> Camera {
        if !self.moved {
            return self.initial;
        }
        let dir = Vec3::new(self.pitch.cos() * self.yaw.sin(), self.pitch.sin(), self.pitch.cos() * self.yaw.cos());
        Camera { eye: self.target + dir * self.distance, target: self.target, up: Vec3::Y, ..self.initial }
    }

    /// Orbit by a mouse drag of (dx, dy) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.005;
        self.pitch = (self.pitch + dy * 0.005).clamp(-MAX_PITCH, MAX_PITCH);
        self.moved = true;
    }

    /// Zoom by `lines` wheel steps (positive: closer).
    pub fn zoom(&mut self, lines: f32) {
        // Never through the target, never to infinity.
        self.distance = (self.distance * 0.9f32.powf(lines)).clamp(self.scale * 1e-3, self.scale * 1e3);
        self.moved = true;
    }

    /// Fly: forward (W/S), right (D/A), up (E/Q), in steps of 2 % of the scene size.
    pub fn fly(&mut self, forward: f32, right: f32, up: f32) {
        let cam = self.camera();
        let f = (cam.target - cam.eye).normalize_or_zero();
        let r = f.cross(Vec3::Y).normalize_or_zero();
        let step = self.scale * 0.02;
        self.target += (f * forward + r * right + Vec3::Y * up) * step;
        self.moved = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(1.0, 2.0, 5.0),
            target: Vec3::new(0.0, 1.0, 0.0),
            up: Vec3::Y,
            fov_y_deg: 40.0,
            near: 0.1,
            far: 50.0,
        }
    }

    #[test]
    fn unmoved_is_the_scene_camera_and_orbit_keeps_the_distance() {
        let mut c = CameraControl::new(cam(), 10.0);
        assert_eq!(c.camera(), cam());
        let d0 = (cam().eye - cam().target).length();
        c.orbit(100.0, 0.0);
        let moved = c.camera();
        assert!(((moved.eye - moved.target).length() - d0).abs() < 1e-4);
        assert!(moved.check().is_ok());
        // Orbit to the pole and beyond: pitch is clamped, the camera stays valid.
        c.orbit(0.0, 10_000.0);
        assert!(c.camera().check().is_ok());
        c.zoom(1000.0);
        assert!(c.camera().check().is_ok());
        c.fly(1.0, 1.0, 1.0);
        assert!(c.camera().check().is_ok());
    }
}
