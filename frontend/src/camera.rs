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
/// Time constant of the follow camera's smoothing, seconds: after this long the target has
/// covered about 63% of the way to the pelvis.
pub const FOLLOW_TIME_CONSTANT_S: f32 = 0.2;
/// Longest time step one [`OrbitCamera::follow`] call smooths over, seconds.
pub const FOLLOW_MAX_STEP_S: f32 = 0.25;
/// Farthest orbit distance in follow mode, metres.
pub const FOLLOW_DISTANCE: f32 = 3.6;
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

    /// Follow mode: moves the target towards `goal` (world frame, e.g. the pelvis) by
    /// exponential smoothing with time constant [`FOLLOW_TIME_CONSTANT_S`] over `dt_s` seconds
    /// (clamped to `0..=`[`FOLLOW_MAX_STEP_S`]). Angles and distance stay, so orbiting and
    /// zooming still work while following. A non-finite goal leaves the camera as it is.
    pub fn follow(&mut self, goal: Vec3, dt_s: f32) {
        if !goal.is_finite() {
            return;
        }
        let dt = if dt_s.is_finite() {
            dt_s.clamp(0.0, FOLLOW_MAX_STEP_S)
        } else {
            0.0
        };
        let blend = 1.0 - (-dt / FOLLOW_TIME_CONSTANT_S).exp();
        self.target += (goal - self.target) * blend;
    }

    /// This camera turned into a follow camera aimed at `goal`: no farther than
    /// [`FOLLOW_DISTANCE`], so that the person fills more of the view than in a framing of the
    /// whole motion.
    pub fn following(mut self, goal: Vec3) -> Self {
        if goal.is_finite() {
            self.target = goal;
        }
        self.distance = self.distance.min(FOLLOW_DISTANCE);
        self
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

    #[test]
    fn following_moves_smoothly_towards_the_goal_and_converges() {
        let mut cam = OrbitCamera::default().following(Vec3::ZERO);
        assert_eq!(cam.target, Vec3::ZERO);
        let goal = Vec3::new(1.0, 0.9, 2.0);
        // One time constant covers about 63% of the way, never overshooting.
        cam.follow(goal, FOLLOW_TIME_CONSTANT_S);
        let covered = cam.target.length() / goal.length();
        assert!((covered - 0.632).abs() < 0.01, "{covered}");
        // Ten small steps make the same progress as one big one.
        let mut a = OrbitCamera::default().following(Vec3::ZERO);
        for _ in 0..10 {
            a.follow(goal, 0.01);
        }
        let mut b = OrbitCamera::default().following(Vec3::ZERO);
        b.follow(goal, 0.1);
        assert!(a.target.distance(b.target) < 1e-5);
        for _ in 0..80 {
            cam.follow(goal, 1.0 / 60.0);
        }
        assert!(cam.target.distance(goal) < 0.01, "{}", cam.target);
        // No time, a bad time or a bad goal: no move. A long gap moves by at most the step limit.
        let before = cam;
        cam.follow(Vec3::ZERO, 0.0);
        cam.follow(Vec3::ZERO, f32::NAN);
        cam.follow(Vec3::NAN, 0.1);
        assert_eq!(cam, before);
        let mut far = OrbitCamera::default().following(Vec3::ZERO);
        far.follow(Vec3::X, 100.0);
        let limit = 1.0 - (-FOLLOW_MAX_STEP_S / FOLLOW_TIME_CONSTANT_S).exp();
        assert!((far.target.x - limit).abs() < 1e-5);
    }

    #[test]
    fn the_follow_camera_keeps_its_angles_and_comes_closer() {
        let framed =
            OrbitCamera::framing(Vec3::new(-0.6, 0.0, -0.6), Vec3::new(0.6, 1.9, 6.0), 1.6);
        assert!(framed.distance > FOLLOW_DISTANCE);
        let pelvis = Vec3::new(0.0, 0.95, 3.0);
        let cam = framed.following(pelvis);
        assert_eq!((cam.yaw, cam.pitch), (framed.yaw, framed.pitch));
        assert_eq!(cam.distance, FOLLOW_DISTANCE);
        // The pelvis is at the centre of the view.
        let p = ndc(&cam, 1.6, pelvis);
        assert!(p.x.abs() < 1e-5 && p.y.abs() < 1e-5, "{p}");
        let near = OrbitCamera {
            distance: 2.0,
            ..OrbitCamera::default()
        };
        assert_eq!(near.following(pelvis).distance, 2.0);
    }
}
