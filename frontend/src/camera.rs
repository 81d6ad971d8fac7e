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

/// Yaw of the view that frames a motion: from the person's right and a little in front. The
/// person starts facing +z, so walking forward moves to the right of the screen.
pub const MOTION_VIEW_YAW: f32 = -1.3;
/// Pitch of the view that frames a motion: slightly from above.
pub const MOTION_VIEW_PITCH: f32 = 0.25;
/// Share of the half field of view, in each direction, that a framed box may fill.
const FRAMING_FILL: f32 = 0.85;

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

    /// A camera at the motion view's angles ([`MOTION_VIEW_YAW`], [`MOTION_VIEW_PITCH`]) aimed
    /// at the centre of the world-frame box `lo..hi` and just far enough away that the whole
    /// box is in view for a viewport of width/height `aspect`. A non-finite box gives the
    /// default camera.
    pub fn framing(lo: Vec3, hi: Vec3, aspect: f32) -> Self {
        let base = Self {
            yaw: MOTION_VIEW_YAW,
            pitch: MOTION_VIEW_PITCH,
            ..Self::default()
        };
        if !lo.is_finite() || !hi.is_finite() {
            return Self::default();
        }
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let (lo, hi) = (lo.min(hi), lo.max(hi));
        let target = 0.5 * (lo + hi);
        let towards_eye = Self {
            target: Vec3::ZERO,
            distance: 1.0,
            ..base
        }
        .eye();
        let forward = -towards_eye;
        let right = forward.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::X);
        let up = right.cross(forward);
        let tan_y = (0.5 * base.fov_y).tan() * FRAMING_FILL;
        let tan_x = tan_y * aspect;
        let mut distance = MIN_DISTANCE;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let r = corner - target;
            // Depth of the corner in front of the eye is `distance - r·towards_eye`.
            let toward = r.dot(towards_eye);
            distance = distance
                .max(toward + r.dot(right).abs() / tan_x)
                .max(toward + r.dot(up).abs() / tan_y);
        }
        Self {
            target,
            distance: distance.clamp(MIN_DISTANCE, MAX_DISTANCE),
            ..base
        }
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

    fn ndc(cam: &OrbitCamera, aspect: f32, p: Vec3) -> Vec3 {
        let clip = cam.clip_from_world(aspect) * p.extend(1.0);
        clip.truncate() / clip.w
    }

    #[test]
    fn framing_keeps_the_whole_box_in_view_and_fills_it() {
        for (lo, hi, aspect) in [
            (
                Vec3::new(-0.6, 0.0, -0.6),
                Vec3::new(0.6, 1.9, 3.6),
                16.0 / 9.0,
            ),
            (Vec3::new(-0.6, 0.0, -0.6), Vec3::new(0.6, 1.9, 3.6), 0.6),
            (Vec3::new(-2.0, 0.0, -1.0), Vec3::new(1.0, 1.0, 1.0), 1.3),
        ] {
            let cam = OrbitCamera::framing(lo, hi, aspect);
            let mut widest = 0.0f32;
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let p = ndc(&cam, aspect, corner);
                assert!(p.x.abs() <= FRAMING_FILL + 1e-3, "{lo} {hi} {aspect}: {p}");
                assert!(p.y.abs() <= FRAMING_FILL + 1e-3, "{lo} {hi} {aspect}: {p}");
                assert!(p.z > 0.0 && p.z < 1.0);
                widest = widest.max(p.x.abs()).max(p.y.abs());
            }
            // Not needlessly far: some corner touches the margin.
            assert!(widest > FRAMING_FILL - 0.02, "{lo} {hi} {aspect}: {widest}");
        }
    }

    #[test]
    fn in_the_motion_view_walking_forward_moves_right_on_screen() {
        let cam = OrbitCamera::framing(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.8, 3.5), 1.6);
        let start = ndc(&cam, 1.6, Vec3::new(0.0, 0.9, 0.0));
        let later = ndc(&cam, 1.6, Vec3::new(0.0, 0.9, 2.0));
        assert!(later.x - start.x > 0.3, "{start} {later}");
        let bad = OrbitCamera::framing(Vec3::NAN, Vec3::ONE, 1.0);
        assert_eq!(bad, OrbitCamera::default());
    }

    #[test]
    fn degenerate_aspect_gives_a_finite_matrix() {
        let m = OrbitCamera::default().clip_from_world(0.0);
        assert!(m.to_cols_array().iter().all(|x| x.is_finite()));
    }
}
