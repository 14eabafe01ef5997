//! The pinhole camera: right-handed, Y up, looking from `eye` at `target`.

use glam::{Mat4, Vec3};

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// Checks that the camera defines a finite, invertible view and projection.
    pub fn check(&self) -> Result<(), String> {
        for (name, v) in [("eye", self.eye), ("target", self.target), ("up", self.up)] {
            if !v.is_finite() {
                return Err(format!("camera {name} {v:?} is not finite"));
            }
        }
        let forward = self.target - self.eye;
        // Relative to the scale of the numbers involved, so that a camera at 1e5 works too.
        let scale = self.eye.abs().max_element().max(self.target.abs().max_element()).max(1.0);
        if forward.length() <= 1e-6 * scale {
            return Err(format!("camera eye {:?} equals target {:?}: no view direction", self.eye, self.target));
        }
        if self.up.length() <= 1e-12 {
            return Err("camera up is a zero vector".into());
        }
        let sin = forward.normalize().cross(self.up.normalize()).length();
        if sin < 1e-4 {
            return Err(format!(
                "camera up {:?} is parallel to the view direction {:?}: choose another up",
                self.up,
                forward.normalize()
            ));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 179.0) {
            return Err(format!("camera fov_y {} must lie in (0, 179) degrees", self.fov_y_deg));
        }
        if !(self.near > 0.0 && self.near.is_finite()) {
            return Err(format!("camera near {} must be positive", self.near));
        }
        if !(self.far > self.near && self.far.is_finite()) {
            return Err(format!("camera far {} must be greater than near {}", self.far, self.near));
        }
        Ok(())
    }

    /// World to view.
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// View to Vulkan clip space: reversed depth (1 at near, 0 at far: the depth test
    /// keeps the greater, and a float depth buffer resolves two surfaces 1 mm apart at
    /// 1,000 units with near at 0.001, which standard depth cannot), Y pointing down in
    /// NDC so that the image comes out upright.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        self.projection_widened(1.0, aspect)
    }

    /// The projection of a frustum `scale` times as tall as the camera's (the same eye
    /// and centre), of `aspect`: the visible image with a guard band around it.
    pub fn projection_widened(&self, scale: f32, aspect: f32) -> Mat4 {
        let fov = 2.0 * (self.tan_half_fov() * scale).atan();
        // glam's right-handed projection with near and far swapped maps near to 1 and far
        // to 0.
        let mut p = Mat4::perspective_rh(fov, aspect, self.far, self.near);
        p.y_axis.y = -p.y_axis.y;
        p
    }

    /// tan(fov_y / 2).
    pub fn tan_half_fov(&self) -> f32 {
        (self.fov_y_deg.to_radians() * 0.5).tan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn degenerate_cameras_are_rejected() {
        assert!(cam().check().is_ok());
        let mut c = cam();
        c.target = c.eye;
        assert!(c.check().unwrap_err().contains("equals target"));
        let mut c = cam();
        c.up = c.target - c.eye;
        assert!(c.check().unwrap_err().contains("parallel"));
        let mut c = cam();
        c.near = 0.0;
        assert!(c.check().is_err());
    }

    #[test]
    fn projection_puts_the_target_at_the_centre_and_up_at_the_top() {
        let c = cam();
        let vp = c.projection(16.0 / 9.0) * c.view();
        let centre = vp.project_point3(c.target);
        assert!(centre.x.abs() < 1e-5 && centre.y.abs() < 1e-5);
        assert!(centre.z > 0.0 && centre.z < 1.0);
        // Reversed depth: the near plane at 1, the far plane at 0, nearer points greater.
        let forward = (c.target - c.eye).normalize();
        let at = |d: f32| vp.project_point3(c.eye + forward * d).z;
        assert!((at(c.near) - 1.0).abs() < 1e-5 && at(c.far).abs() < 1e-5, "{} {}", at(c.near), at(c.far));
        assert!(at(1.0) > at(2.0));
        let above = vp.project_point3(c.target + Vec3::Y * 0.5);
        assert!(above.y < 0.0, "Vulkan NDC y points down: above the target is negative, got {}", above.y);
    }
}
