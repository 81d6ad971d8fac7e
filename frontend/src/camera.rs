//! The orbit camera: yaw and pitch around a target, at a distance.

use glam::{Mat4, Vec3};

/// A camera that orbits `target`. Angles in radians; yaw 0 looks along -z (from +z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.9, 0.0),
            yaw: 0.5,
            pitch: 0.25,
            distance: 4.0,
            fov_y: 45f32.to_radians(),
        }
    }
}

/// Closest and farthest orbit distances, metres.
pub const MIN_DISTANCE: f32 = 0.5;
pub const MAX_DISTANCE: f32 = 40.0;
const MAX_PITCH: f32 = 1.45;
const MIN_PITCH: f32 = -0.2;

impl OrbitCamera {
    /// The eye position in world coordinates.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(sy * cp, sp, cy * cp)
    }

    /// View matrix: camera from world.
    pub fn camera_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// Projection times view: clip from world (depth 0..1, as wgpu wants).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, 0.05, 200.0)
            * self.camera_from_world()
    }

    /// Rotates by a pointer drag of `dx`, `dy` pixels.
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(MIN_PITCH, MAX_PITCH);
    }

    /// Zooms by a wheel delta (positive: away).
    pub fn zoom(&mut self, wheel_delta: f32) {
        let factor = (wheel_delta * 0.001).clamp(-0.5, 0.5).exp();
        self.distance = (self.distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }

    /// Back to the default view.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_centre_of_the_screen() {
        let cam = OrbitCamera::default();
        let clip = cam.clip_from_world(16.0 / 9.0) * cam.target.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() < 1e-5 && ndc.y.abs() < 1e-5, "{ndc}");
        assert!(ndc.z > 0.0 && ndc.z < 1.0);
    }

    #[test]
    fn drag_rotates_zoom_clamps_and_reset_restores() {
        let mut cam = OrbitCamera::default();
        let eye0 = cam.eye();
        cam.drag(100.0, 0.0);
        assert!((cam.eye() - eye0).length() > 0.5);
        assert!(((cam.eye() - cam.target).length() - cam.distance).abs() < 1e-4);
        cam.drag(0.0, 1e6);
        assert!(cam.pitch <= 1.45);
        for _ in 0..100 {
            cam.zoom(1000.0);
        }
        assert_eq!(cam.distance, MAX_DISTANCE);
        for _ in 0..100 {
            cam.zoom(-1000.0);
        }
        assert_eq!(cam.distance, MIN_DISTANCE);
        cam.reset();
        assert_eq!(cam, OrbitCamera::default());
    }

    #[test]
    fn degenerate_aspect_gives_a_finite_matrix() {
        let m = OrbitCamera::default().clip_from_world(0.0);
        assert!(m.to_cols_array().iter().all(|x| x.is_finite()));
    }
}
