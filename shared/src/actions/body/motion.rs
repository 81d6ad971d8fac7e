//! How the movements of the body alone are synthesised: key poses on the synthesiser's targets
//! (pelvis, feet, hands, spine) in the body's own frame, each starting where the last step ended.

use core::f32::consts::{PI, TAU};

use glam::Vec3;

use crate::motion::FPS;
use crate::motion::rig::joint;
use crate::motion::solve::smooth;
use crate::motion::synth::{Builder, Posture, lerp, side_index};
use crate::motion::targets::{FrameTargets, HandTarget, forward, left};
use crate::plan::{Direction, Movement, Side};

/// How high the pelvis joint sits above the floor when sitting on it, metres.
const FLOOR_SIT_PELVIS_M: f32 = 0.12;
/// How high the pelvis joint lies above the floor, metres.
const FLOOR_LIE_PELVIS_M: f32 = 0.1;
/// How high a jump lifts the feet, metres (a standing jump lasts about 0.4 s in the air).
const JUMP_RISE_M: f32 = 0.2;
/// How far one jump or hop forward goes, metres.
const JUMP_REACH_M: f32 = 0.6;

/// The body's own frame now: the pelvis, forward and left.
#[derive(Clone, Copy)]
struct Frame {
    pelvis: Vec3,
    fwd: Vec3,
    lft: Vec3,
}

impl Frame {
    fn of(f: &FrameTargets) -> Frame {
        Frame {
            pelvis: f.pelvis,
            fwd: forward(f.heading),
            lft: left(f.heading),
        }
    }
    /// A point `ahead` forward, `side` to the left and `up` above the pelvis.
    fn at(&self, ahead: f32, side: f32, up: f32) -> Vec3 {
        self.pelvis + self.fwd * ahead + self.lft * side + Vec3::Y * up
    }
}

/// A hand target with full weight.
fn hand(grip: Vec3, fingers: Vec3, palm: Vec3) -> HandTarget {
    HandTarget {
        weight: 1.0,
        grip,
        fingers: fingers.normalize_or(Vec3::Y),
        palm: palm.normalize_or(Vec3::Z),
        spin: false,
    }
}

/// Blends a hand from `from` towards `to` by `w` (weight and position).
fn blend_hand(from: HandTarget, to: HandTarget, w: f32) -> HandTarget {
    let w = w.clamp(0.0, 1.0);
    if from.weight <= 0.0 {
        return HandTarget { weight: w, ..to };
    }
    HandTarget {
        weight: lerp(from.weight, to.weight, w),
        grip: from.grip.lerp(to.grip, w),
        fingers: from.fingers.lerp(to.fingers, w).normalize_or(to.fingers),
        palm: from.palm.lerp(to.palm, w).normalize_or(to.palm),
        spin: to.spin,
    }
}

/// Rises over the first `a` and falls over the last `b` of `x` in [0, 1].
fn envelope(x: f32, a: f32, b: f32) -> f32 {
    smooth(x / a).min(smooth((1.0 - x) / b))
}

impl Builder<'_> {
    /// The shoulder height above the pelvis and the shoulders' half width, from the rig.
    fn shoulder(&self) -> (f32, f32) {
        let p = self.rig.rest(joint::PELVIS);
        let s = self.rig.rest(joint::SHOULDER[0]);
        (s.y - p.y, s.x.abs())
    }

    /// The side a one-sided movement uses: the named one, else the style's hand.
    fn side_or_handed(&self, side: Option<Side>) -> usize {
        side.map_or(self.style.handed, side_index)
    }

    pub(crate) fn body_move(
        &mut self,
        movement: Movement,
        side: Option<Side>,
        direction: Option<Direction>,
        count: Option<u32>,
        duration_s: Option<f32>,
    ) {
        if !movement.ends_down() && !movement.arms_only() && self.posture != Posture::Standing {
            self.stand();
        }
        let reps = count.map(|c| c.clamp(1, 50) as usize);
        match movement {
            Movement::Wave => self.wave(self.side_or_handed(side), reps.unwrap_or(3), duration_s),
            Movement::Clap => self.clap(reps.unwrap_or(4), duration_s),
            Movement::Point => self.point(self.side_or_handed(side), duration_s),
            Movement::Salute => self.salute(side.map_or(1, side_index), duration_s),
            Movement::Stretch => self.stretch(duration_s),
            Movement::Shrug => self.shrug(reps.unwrap_or(1)),
            Movement::Bow => self.bow(reps.unwrap_or(1), duration_s),
            Movement::Squat => self.squat(reps.unwrap_or(1), duration_s),
            Movement::LookAround => self.look_around(duration_s),
            Movement::Punch => self.punch(side.map(side_index), reps.unwrap_or(3)),
            Movement::Kick => self.kick_air(side.map_or(1, side_index), reps.unwrap_or(1)),
            Movement::Jump => self.jumps(direction, reps.unwrap_or(1), false),
            Movement::Hop => self.hops(side.map(side_index), direction, reps.unwrap_or(3)),
            Movement::JumpingJacks => self.jumps(None, reps.unwrap_or(4), true),
            Movement::JogInPlace => self.jog_in_place(reps, duration_s),
            Movement::Dance => self.dance(duration_s),
            Movement::Crouch => self.get_down(Movement::Crouch, duration_s),
            Movement::Kneel => self.get_down(Movement::Kneel, duration_s),
            Movement::SitOnFloor => self.get_down(Movement::SitOnFloor, duration_s),
            Movement::LieOnFloor => self.get_down(Movement::LieOnFloor, duration_s),
        }
    }

    /// Raises the hands to `to(frame, x)` over `up` frames, moves them with `to` for `n` frames,
    /// and lets them hang again over `down` frames; `body` shapes the rest of each frame.
    fn arms_gesture(
        &mut self,
        up: usize,
        n: usize,
        down: usize,
        to: impl Fn(&Frame, f32) -> [Option<HandTarget>; 2],
        body: impl Fn(&mut FrameTargets, f32),
    ) {
        let start = self.cur;
        let total = up + n + down;
        for k in 1..=total {
            let mut f = start;
            let x = k as f32 / total as f32;
            body(&mut f, x);
            let fr = Frame::of(&f);
            let t = if k <= up {
                0.0
            } else {
                ((k - up) as f32 / n.max(1) as f32).min(1.0)
            };
            let targets = to(&fr, t);
            let w = if k <= up {
                smooth(k as f32 / up.max(1) as f32)
            } else if k > up + n {
                1.0 - smooth((k - up - n) as f32 / down.max(1) as f32)
            } else {
                1.0
            };
            for s in 0..2 {
                if let Some(target) = targets[s] {
                    f.hands[s] = blend_hand(start.hands[s], target, w);
                }
            }
            self.push(f);
        }
        for s in 0..2 {
            self.cur.hands[s] = HandTarget::FREE;
        }
    }

    fn wave(&mut self, s: usize, reps: usize, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        let sign = if s == 0 { 1.0 } else { -1.0 };
        let n = self.frames_for(duration_s, 0.55 * reps as f32, 0.5);
        let cycles = reps as f32;
        self.arms_gesture(
            12,
            n,
            12,
            move |fr, t| {
                let sway = 0.1 * libm::sinf(TAU * cycles * t);
                let grip = fr.at(0.15, sign * (sw + 0.22 + sway), sh + 0.22);
                let mut out = [None, None];
                out[s] = Some(hand(grip, Vec3::Y + fr.lft * sign * sway, fr.fwd));
                out
            },
            |_, _| {},
        );
    }

    fn clap(&mut self, reps: usize, duration_s: Option<f32>) {
        let (sh, _) = self.shoulder();
        let n = self.frames_for(duration_s, 0.45 * reps as f32, 0.4);
        let cycles = reps as f32;
        self.arms_gesture(
            10,
            n,
            10,
            move |fr, t| {
                // Open at the start of each beat, the palms meeting at its middle.
                let open = 0.5 + 0.5 * libm::cosf(TAU * cycles * t);
                let gap = 0.02 + 0.16 * open;
                let centre = fr.at(0.32, 0.0, sh - 0.12);
                let fingers = fr.fwd + Vec3::Y * 0.8;
                [
                    Some(hand(centre + fr.lft * gap, fingers, -fr.lft)),
                    Some(hand(centre - fr.lft * gap, fingers, fr.lft)),
                ]
            },
            |_, _| {},
        );
    }

    fn point(&mut self, s: usize, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        let sign = if s == 0 { 1.0 } else { -1.0 };
        let n = self.frames_for(duration_s, 1.2, 0.4);
        self.arms_gesture(
            14,
            n,
            14,
            move |fr, _| {
                let mut out = [None, None];
                out[s] = Some(hand(
                    fr.at(0.62, sign * (sw + 0.05), sh + 0.02),
                    fr.fwd,
                    Vec3::NEG_Y,
                ));
                out
            },
            |_, _| {},
        );
    }

    fn salute(&mut self, s: usize, duration_s: Option<f32>) {
        let head = self.rig.rest(joint::HEAD).y - self.rig.rest(joint::PELVIS).y;
        let sign = if s == 0 { 1.0 } else { -1.0 };
        let n = self.frames_for(duration_s, 1.2, 0.4);
        self.arms_gesture(
            14,
            n,
            14,
            move |fr, _| {
                let mut out = [None, None];
                out[s] = Some(hand(
                    fr.at(0.12, sign * 0.07, head + 0.06),
                    -fr.lft * sign + Vec3::Y * 0.3,
                    -fr.fwd,
                ));
                out
            },
            |_, _| {},
        );
    }

    fn stretch(&mut self, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        let n = self.frames_for(duration_s, 1.6, 0.6);
        let (up, down) = (20, 18);
        let total = (up + n + down) as f32;
        let rise = up as f32 / total;
        self.arms_gesture(
            up,
            n,
            down,
            move |fr, _| {
                let at = |sign: f32| fr.at(0.02, sign * (sw - 0.02), sh + 0.6);
                [
                    Some(hand(at(1.0), Vec3::Y, fr.fwd)),
                    Some(hand(at(-1.0), Vec3::Y, fr.fwd)),
                ]
            },
            move |f, x| {
                let e = envelope(x, rise, 0.3);
                f.shrug = [e; 2];
                f.bend -= 0.15 * e;
                f.look_down -= 0.3 * e;
            },
        );
    }

    fn shrug(&mut self, reps: usize) {
        for _ in 0..reps {
            self.animate(22, |_, x, s| {
                let mut f = *s;
                let e = envelope(x, 0.35, 0.45);
                f.shrug = [e; 2];
                f.look_down = s.look_down - 0.05 * e;
                f
            });
        }
    }

    fn bow(&mut self, reps: usize, duration_s: Option<f32>) {
        let n = self.frames_for(duration_s.map(|d| d / reps as f32), 1.8, 0.6);
        for _ in 0..reps {
            self.animate(n, |_, x, s| {
                let mut f = *s;
                let e = envelope(x, 0.4, 0.4);
                f.bend = s.bend + 0.85 * e;
                f.pelvis_tilt.x = s.pelvis_tilt.x + 0.25 * e;
                f.look_down = s.look_down + 0.3 * e;
                f
            });
        }
    }

    fn squat(&mut self, reps: usize, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        let n = self.frames_for(duration_s.map(|d| d / reps as f32), 1.8, 0.8);
        for _ in 0..reps {
            let start = self.cur;
            self.arms_gesture(
                n / 3,
                n / 3,
                n - 2 * (n / 3),
                move |fr, _| {
                    let at = |sign: f32| fr.at(0.5, sign * sw, sh);
                    [
                        Some(hand(at(1.0), fr.fwd, Vec3::NEG_Y)),
                        Some(hand(at(-1.0), fr.fwd, Vec3::NEG_Y)),
                    ]
                },
                move |f, x| {
                    let e = envelope(x, 0.45, 0.45);
                    let fwd = forward(start.heading);
                    f.pelvis = start.pelvis - Vec3::Y * (0.42 * e) - fwd * (0.12 * e);
                    f.pelvis_tilt.x = start.pelvis_tilt.x + 0.55 * e;
                    f.bend = start.bend + 0.3 * e;
                },
            );
        }
    }

    fn look_around(&mut self, duration_s: Option<f32>) {
        let n = self.frames_for(duration_s, 3.0, 1.2);
        let first = if self.rng.range_f32(0.0, 1.0) < 0.5 {
            1.0
        } else {
            -1.0
        };
        self.animate(n, move |_, x, s| {
            let mut f = *s;
            // Left, right, back to the front.
            let turn = first * 0.7 * libm::sinf(TAU * x) * smooth(x / 0.15);
            f.twist = s.twist + turn;
            f.pelvis_tilt.y = s.pelvis_tilt.y + 0.3 * turn;
            f.look_down = s.look_down - 0.05 * libm::sinf(PI * x);
            f
        });
    }

    fn punch(&mut self, side: Option<usize>, reps: usize) {
        let (sh, sw) = self.shoulder();
        let first = side.unwrap_or(self.style.handed);
        let alternate = side.is_none();
        let per = 18;
        let n = per * reps;
        self.arms_gesture(
            10,
            n,
            12,
            move |fr, t| {
                let beat = (t * reps as f32).min(reps as f32 - 1e-4);
                let i = beat as usize;
                let x = beat - i as f32;
                let striking = if alternate && i % 2 == 1 {
                    1 - first
                } else {
                    first
                };
                // Out fast, back slower.
                let reach = if x < 0.4 {
                    smooth(x / 0.4)
                } else {
                    1.0 - smooth((x - 0.4) / 0.6)
                };
                let mut out = [None, None];
                for s in 0..2 {
                    let sign = if s == 0 { 1.0 } else { -1.0 };
                    let guard = fr.at(0.28, sign * (sw - 0.06), sh - 0.05);
                    let strike = fr.at(0.68, sign * (sw - 0.12), sh);
                    let at = if s == striking {
                        guard.lerp(strike, reach)
                    } else {
                        guard
                    };
                    out[s] = Some(hand(at, fr.fwd, -fr.lft * sign));
                }
                out
            },
            |_, _| {},
        );
    }

    fn kick_air(&mut self, s: usize, reps: usize) {
        for _ in 0..reps {
            let start = self.cur;
            let fwd = forward(start.heading);
            self.animate(22, move |_, x, st| {
                let mut f = *st;
                let e = envelope(x, 0.4, 0.6);
                f.feet[s].ground = start.feet[s].ground + fwd * (0.45 * e) + Vec3::Y * (0.45 * e);
                f.feet[s].pitch = -0.4 * e;
                f.bend = start.bend - 0.12 * e;
                f.pelvis = start.pelvis - fwd * (0.05 * e);
                f
            });
        }
    }

    /// Jumps on both feet `reps` times (forward or sideways when `direction` says so); with
    /// `jacks`, the feet land apart and the hands meet overhead on every other landing.
    fn jumps(&mut self, direction: Option<Direction>, reps: usize, jacks: bool) {
        let (sh, sw) = self.shoulder();
        let reach = 0.9 * (self.rig.arm_lengths[0].0 + self.rig.arm_lengths[0].1);
        let flight = flight_frames(JUMP_RISE_M * if jacks { 0.4 } else { 1.0 });
        let dip = if jacks { 7 } else { 9 };
        for r in 0..reps {
            let start = self.cur;
            let fwd = forward(start.heading);
            let lft = left(start.heading);
            let travel = match direction {
                Some(d) => self.world_dir(d) * JUMP_REACH_M,
                None => Vec3::ZERO,
            };
            let apart = if jacks && r % 2 == 0 { 0.22 } else { 0.0 };
            let rise = JUMP_RISE_M * if jacks { 0.4 } else { 1.0 };
            let total = dip + flight + dip;
            let mut feet_to = start.feet;
            let mid = 0.5 * (start.feet[0].ground + start.feet[1].ground);
            for s in 0..2 {
                let sign = if s == 0 { 1.0 } else { -1.0 };
                let half = self.rig.stance_half_width + apart;
                let rel = (start.feet[s].ground - mid).dot(fwd);
                feet_to[s].ground = mid + travel + lft * (sign * half) + fwd * rel;
                feet_to[s].ground.y = 0.0;
            }
            for k in 1..=total {
                let mut f = start;
                let (crouch, air, along) = jump_phase(k, dip, flight);
                for s in 0..2 {
                    f.feet[s].ground = start.feet[s].ground.lerp(feet_to[s].ground, along)
                        + Vec3::Y * (rise * air);
                    f.feet[s].pitch = 0.25 * air;
                }
                f.pelvis = start.pelvis + travel * along + Vec3::Y * (rise * air - 0.16 * crouch);
                f.bend = start.bend + 0.25 * crouch;
                f.pelvis_tilt.x = start.pelvis_tilt.x + 0.2 * crouch;
                if jacks {
                    // The straight arms swing up sideways on an arc to overhead and back down.
                    let arms = smooth(k as f32 / total as f32);
                    let overhead = if r % 2 == 0 { arms } else { 1.0 - arms };
                    let angle = 0.25 + 2.6 * overhead;
                    let fr = Frame::of(&f);
                    for s in 0..2 {
                        let sign = if s == 0 { 1.0 } else { -1.0 };
                        let out = fr.lft * sign;
                        let at = fr.at(0.05, sign * sw, sh)
                            + (out * libm::sinf(angle) - Vec3::Y * libm::cosf(angle)) * reach;
                        let target = hand(
                            at,
                            out * libm::sinf(angle) - Vec3::Y * libm::cosf(angle),
                            fr.fwd,
                        );
                        let w = if r == 0 { smooth(k as f32 / 6.0) } else { 1.0 };
                        let last = r + 1 == reps;
                        let w = if last {
                            w.min(1.0 - smooth((k as f32 - (total - 6) as f32) / 6.0))
                        } else {
                            w
                        };
                        f.hands[s] = blend_hand(HandTarget::FREE, target, w);
                    }
                }
                self.push(f);
            }
        }
        if jacks {
            self.cur.hands = [HandTarget::FREE; 2];
        }
    }

    /// Hops on one foot (`stand`, else the style's), the other held up behind.
    fn hops(&mut self, stand: Option<usize>, direction: Option<Direction>, reps: usize) {
        let s = stand.unwrap_or(1 - self.style.handed);
        let lifted = 1 - s;
        let start = self.cur;
        let fwd = forward(start.heading);
        let travel = match direction {
            Some(d) => self.world_dir(d) * (0.5 * JUMP_REACH_M),
            None => Vec3::ZERO,
        };
        let rise = 0.1;
        let flight = flight_frames(rise);
        let dip = 6;
        // Lift the free foot behind, knee bent.
        self.animate(10, move |_, x, st| {
            let mut f = *st;
            let e = smooth(x);
            f.feet[lifted].ground =
                start.feet[lifted].ground - fwd * (0.12 * e) + Vec3::Y * (0.28 * e);
            f.feet[lifted].pitch = 0.5 * e;
            f
        });
        for _ in 0..reps {
            let from = self.cur;
            let total = dip + flight + dip;
            for k in 1..=total {
                let mut f = from;
                let (crouch, air, along) = jump_phase(k, dip, flight);
                let lift = Vec3::Y * (rise * air);
                f.feet[s].ground = from.feet[s].ground + travel * along + lift;
                f.feet[lifted].ground = from.feet[lifted].ground + travel * along + lift;
                f.pelvis = from.pelvis + travel * along + lift - Vec3::Y * (0.08 * crouch);
                self.push(f);
            }
        }
        let end = self.cur;
        let mut down = end.feet[lifted];
        down.ground = end.feet[s].ground + (start.feet[lifted].ground - start.feet[s].ground);
        down.ground.y = 0.0;
        down.pitch = 0.0;
        self.animate(10, move |_, x, st| {
            let mut f = *st;
            let e = smooth(x);
            f.feet[lifted].ground = end.feet[lifted].ground.lerp(down.ground, e);
            f.feet[lifted].pitch = lerp(end.feet[lifted].pitch, 0.0, e);
            f
        });
    }

    fn jog_in_place(&mut self, steps: Option<usize>, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        let per = 10;
        let steps = match (steps, duration_s) {
            (Some(n), _) => n,
            (None, Some(d)) => ((d * FPS as f32) / per as f32).round().max(2.0) as usize,
            (None, None) => 10,
        };
        let start = self.cur;
        let n = per * steps;
        self.arms_gesture(
            8,
            n,
            8,
            move |fr, t| {
                let phase = PI * steps as f32 * t;
                let mut out = [None, None];
                for s in 0..2 {
                    let sign = if s == 0 { 1.0 } else { -1.0 };
                    let swing = 0.12 * libm::sinf(phase + if s == 0 { 0.0 } else { PI });
                    let at = fr.at(0.12 + swing, sign * (sw + 0.02), sh - 0.3);
                    out[s] = Some(hand(at, fr.fwd + Vec3::Y, -fr.lft * sign));
                }
                out
            },
            move |f, x| {
                let k = x * (n + 16) as f32 - 8.0;
                if k <= 0.0 || k >= n as f32 {
                    return;
                }
                let step = (k / per as f32) as usize;
                let u = k / per as f32 - step as f32;
                let s = (step + start.feet.len()) % 2;
                let lift = libm::sinf(PI * u);
                f.feet[s].ground = start.feet[s].ground + Vec3::Y * (0.14 * lift);
                f.feet[s].pitch = 0.3 * lift;
                f.pelvis = start.pelvis + Vec3::Y * (0.025 * libm::sinf(PI * u));
                f.bend = start.bend + 0.06;
            },
        );
    }

    fn dance(&mut self, duration_s: Option<f32>) {
        let (sh, sw) = self.shoulder();
        // Beats of about 0.5 s (110 to 125 per minute, by the seed), a step-touch to each side.
        let beat = (FPS as f32 * 60.0 / self.rng.range_f32(110.0, 125.0)).round() as usize;
        let n = self.frames_for(duration_s, 4.0, 1.0);
        let beats = (n / beat).max(2);
        let arms_high = self.rng.range_f32(0.0, 1.0) < 0.5;
        let start = self.cur;
        let lft = left(start.heading);
        let width = 0.22;
        self.arms_gesture(
            beat,
            beats * beat,
            beat,
            move |fr, t| {
                let b = t * beats as f32;
                let swing = libm::sinf(PI * b);
                let mut out = [None, None];
                for s in 0..2 {
                    let sign = if s == 0 { 1.0 } else { -1.0 };
                    let up = if arms_high {
                        sh + 0.25 + 0.2 * sign * swing
                    } else {
                        sh - 0.15 + 0.12 * sign * swing
                    };
                    let at = fr.at(0.25, sign * (sw + 0.15 + 0.05 * swing), up);
                    out[s] = Some(hand(at, Vec3::Y + fr.fwd * 0.3, fr.fwd));
                }
                out
            },
            move |f, x| {
                let k = x * ((beats + 2) * beat) as f32 - beat as f32;
                if k <= 0.0 || k >= (beats * beat) as f32 {
                    return;
                }
                let b = k / beat as f32;
                let i = b as usize;
                let u = b - i as f32;
                // Even beats step out to the left and back, odd beats to the right.
                let s = i % 2;
                let sign = if s == 0 { 1.0 } else { -1.0 };
                let out = libm::sinf(PI * u);
                f.feet[s].ground = start.feet[s].ground
                    + lft * (sign * width * out)
                    + Vec3::Y * (0.06 * libm::sinf(TAU * u).max(0.0));
                f.pelvis = start.pelvis + lft * (sign * 0.5 * width * out)
                    - Vec3::Y * (0.04 * libm::sinf(TAU * b).abs());
                f.side_bend = start.side_bend - sign * 0.08 * out;
                f.twist = start.twist + 0.2 * libm::sinf(PI * b);
                f.pelvis_tilt.z = start.pelvis_tilt.z + sign * 0.06 * out;
            },
        );
    }

    /// Gets down to crouching, kneeling, sitting or lying on the floor, and stays there.
    fn get_down(&mut self, movement: Movement, duration_s: Option<f32>) {
        if let Posture::Floor { movement: now, .. } = self.posture {
            if now == movement {
                self.hold_still(self.frames_for(duration_s, 1.0, 0.3));
                return;
            }
            if movement != Movement::LieOnFloor || now != Movement::SitOnFloor {
                self.stand();
            }
        } else if self.posture != Posture::Standing {
            self.stand();
        }
        let start = self.cur;
        let stand_pelvis = match self.posture {
            Posture::Floor { stand_pelvis, .. } => stand_pelvis,
            _ => start.pelvis,
        };
        let fr = Frame::of(&start);
        let (leg_upper, leg_lower) = self.rig.leg_lengths[0];
        let leg = leg_upper + leg_lower;
        let n = self.frames_for(duration_s, 1.8, 0.8);
        let front = self.style.handed;
        // Sitting and lying, the heels rest on the floor with the toes up.
        let (pelvis, tilt, bend, feet_ahead, back_foot) = match movement {
            Movement::Crouch => (fr.at(-0.1, 0.0, -0.52), 0.7, 0.55, 0.0, None),
            Movement::Kneel => (fr.at(-0.05, 0.0, -0.42), 0.1, 0.1, 0.0, Some(0.42)),
            Movement::SitOnFloor => (
                Vec3::new(fr.pelvis.x, FLOOR_SIT_PELVIS_M, fr.pelvis.z) - fr.fwd * 0.3,
                -0.1,
                0.25,
                0.75 * leg - 0.3,
                None,
            ),
            _ => (
                Vec3::new(fr.pelvis.x, FLOOR_LIE_PELVIS_M, fr.pelvis.z) - fr.fwd * 0.3,
                -1.45,
                -0.05,
                0.95 * leg - 0.3,
                None,
            ),
        };
        let mut feet = start.feet;
        for s in 0..2 {
            feet[s].ground += fr.fwd * feet_ahead;
            feet[s].ground.y = 0.0;
            if let Some(back) = back_foot
                && s != front
            {
                feet[s].ground -= fr.fwd * back;
                feet[s].pitch = 0.9;
            }
            if feet_ahead > 0.0 {
                feet[s].pitch = -0.5;
            }
        }
        // Down through a squat over the feet; to the floor, the legs then slide forward as the
        // pelvis goes down behind them, so that they always reach the feet.
        let squat = start.pelvis - Vec3::Y * 0.4 - fr.fwd * 0.12;
        let to_floor = feet_ahead > 0.0;
        self.animate(n, move |_, x, s| {
            let mut f = *s;
            let travel = if to_floor {
                smooth(((x - 0.45) / 0.55).clamp(0.0, 1.0))
            } else {
                smooth(((x - 0.3) / 0.7).clamp(0.0, 1.0))
            };
            if to_floor {
                let down = smooth((x / 0.45).min(1.0));
                f.pelvis = start.pelvis.lerp(squat, down).lerp(pelvis, travel);
            } else {
                let drop = smooth((x / 0.7).min(1.0));
                let mut p = start.pelvis.lerp(pelvis, travel);
                p.y = lerp(start.pelvis.y, pelvis.y, drop);
                f.pelvis = p;
            }
            for k in 0..2 {
                f.feet[k].ground = start.feet[k].ground.lerp(feet[k].ground, travel);
                f.feet[k].pitch = lerp(start.feet[k].pitch, feet[k].pitch, travel);
            }
            let lie = if movement == Movement::LieOnFloor {
                smooth(((x - 0.5) / 0.5).clamp(0.0, 1.0))
            } else {
                1.0
            };
            f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, tilt, lie * travel);
            f.bend = lerp(start.bend, bend, travel) + 0.35 * libm::sinf(PI * x);
            f.look_down = lerp(start.look_down, if lie > 0.5 { 0.5 } else { 0.25 }, travel);
            f
        });
        self.posture = Posture::Floor {
            movement,
            stand_pelvis: Vec3::new(stand_pelvis.x, self.stand_height, stand_pelvis.z),
            feet: start.feet,
        };
    }

    /// Gets up from the floor to standing where the person got down.
    pub(crate) fn get_up(&mut self) {
        let Posture::Floor {
            movement,
            stand_pelvis,
            feet,
        } = self.posture
        else {
            return;
        };
        let start = self.cur;
        let n = if matches!(movement, Movement::LieOnFloor | Movement::SitOnFloor) {
            self.frames_for(None, 2.0, 1.0)
        } else {
            self.frames_for(None, 1.0, 0.5)
        };
        // From the floor: sit up, draw the feet in and come forward into a squat over them, then
        // rise (getting down, reversed).
        let from_floor = matches!(movement, Movement::LieOnFloor | Movement::SitOnFloor);
        let fwd = forward(start.heading);
        let squat = stand_pelvis - Vec3::Y * 0.4 - fwd * 0.12;
        self.animate(n, move |_, x, s| {
            let mut f = *s;
            let sit_up = smooth((x / 0.4).min(1.0));
            let (travel, p) = if from_floor {
                let tuck = smooth((x / 0.55).min(1.0));
                let rise = smooth(((x - 0.55) / 0.45).clamp(0.0, 1.0));
                (
                    tuck,
                    start.pelvis.lerp(squat, tuck).lerp(stand_pelvis, rise),
                )
            } else {
                let travel = smooth((x / 0.7).min(1.0));
                let rise = smooth(((x - 0.3) / 0.7).clamp(0.0, 1.0));
                let mut p = start.pelvis.lerp(stand_pelvis, travel);
                p.y = lerp(start.pelvis.y, stand_pelvis.y, rise);
                (travel, p)
            };
            f.pelvis = p;
            for k in 0..2 {
                f.feet[k].ground = start.feet[k].ground.lerp(feet[k].ground, travel);
                f.feet[k].pitch = lerp(start.feet[k].pitch, feet[k].pitch, travel);
            }
            f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, 0.0, sit_up);
            f.bend = lerp(start.bend, 0.04, x) + 0.4 * libm::sinf(PI * x);
            f.look_down = lerp(start.look_down, 0.1, x);
            f
        });
        self.posture = Posture::Standing;
    }
}

/// Frame `k` (from 1) of a jump of `dip` frames down, `flight` frames in the air and `dip` frames
/// of landing: how deep the knees bend (down, extending through the first part of the flight,
/// bending again for the landing, rising; no jump between frames), how high the feet are as a
/// fraction of the rise, and how far along its travel the jump is.
pub(crate) fn jump_phase(k: usize, dip: usize, flight: usize) -> (f32, f32, f32) {
    let k = k as f32;
    let (dip, flight) = (dip.max(1) as f32, flight.max(1) as f32);
    let t = (k - dip) / flight;
    let crouch = if k <= dip {
        smooth(k / dip)
    } else if k <= dip + flight {
        (1.0 - smooth(t / 0.4)).max(0.6 * smooth((t - 0.6) / 0.4))
    } else {
        let j = ((k - dip - flight) / dip).min(1.0);
        0.6 * (1.0 - j) + 0.4 * libm::sinf(PI * j)
    };
    let air = if k > dip && k <= dip + flight {
        4.0 * t * (1.0 - t)
    } else {
        0.0
    };
    (crouch, air, smooth(t.clamp(0.0, 1.0)))
}

/// Frames in the air for a jump that lifts the feet `rise` metres: up and down under gravity.
pub(crate) fn flight_frames(rise: f32) -> usize {
    let t = 2.0 * libm::sqrtf(2.0 * rise / crate::motion::synth::moves::GRAVITY);
    ((t * FPS as f32).round() as usize).max(4)
}
