//! The playback clock of a motion: a page clock (seconds) in, the frame index to show out.
//!
//! Platform-free so that it is tested natively; the page feeds it `performance.now()`.

/// Longest clock step taken in one [`Playback::advance`], in seconds. A longer gap (a background
/// tab, a debugger pause) moves the motion on by this much instead of skipping ahead.
pub const MAX_STEP_S: f64 = 0.25;

/// Playback speeds the timeline offers, as multiples of real time.
pub const SPEEDS: [f64; 4] = [0.25, 0.5, 1.0, 2.0];

/// Slowest and fastest speed [`Playback::set_speed`] accepts.
const MIN_SPEED: f64 = 0.05;
const MAX_SPEED: f64 = 8.0;

/// Fraction of a frame by which a position may fall short of a frame boundary and still count
/// as that frame.
const FRAME_TOLERANCE: f64 = 1e-6;

/// Play/pause, loop and scrub state over a clip of `frame_count` frames at `fps`.
#[derive(Debug, Clone, PartialEq)]
pub struct Playback {
    frame_count: usize,
    fps: f64,
    playing: bool,
    looping: bool,
    /// Multiple of real time the clip plays at (1 = 30 fps at 30 fps).
    speed: f64,
    /// Position in frames from the start of the clip, in `[0, frame_count)`.
    position_frames: f64,
    /// The clock reading of the last [`Self::advance`], seconds; `None` before the first.
    last_clock_s: Option<f64>,
    /// Frames that exist so far (`frame_count` once the clip is complete): while a clip is still
    /// being generated, playback waits at its last ready frame instead of passing it.
    available: usize,
}

impl Playback {
    /// A clip of `frame_count` frames at `fps` frames per second, at frame 0, paused, looping.
    /// A non-finite or non-positive `fps` is taken as 30.
    pub fn new(frame_count: usize, fps: f64) -> Self {
        Self {
            frame_count,
            fps: if fps.is_finite() && fps > 0.0 {
                fps
            } else {
                30.0
            },
            playing: false,
            looping: true,
            speed: 1.0,
            position_frames: 0.0,
            last_clock_s: None,
            available: frame_count,
        }
    }

    /// Says how many frames from the start exist (clamped to the clip); the playhead never passes
    /// the last of them.
    pub fn set_available(&mut self, frames: usize) {
        self.available = frames.min(self.frame_count);
        self.position_frames = self
            .position_frames
            .min(self.available.saturating_sub(1) as f64);
    }

    /// Frames from the start that exist.
    pub fn available(&self) -> usize {
        self.available
    }

    /// Number of frames in the clip.
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// Duration of the clip in seconds.
    pub fn duration_s(&self) -> f64 {
        self.frame_count as f64 / self.fps
    }

    /// Whether the clock moves the clip on.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Starts playing. At the end of a clip that does not loop, starts again from frame 0.
    pub fn play(&mut self) {
        if !self.looping && self.frame() + 1 >= self.frame_count {
            self.position_frames = 0.0;
        }
        self.playing = self.frame_count > 0;
    }

    /// Stops the clock; the frame shown stays.
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Play if paused, pause if playing.
    pub fn toggle(&mut self) {
        if self.playing {
            self.pause();
        } else {
            self.play();
        }
    }

    /// Whether playback wraps to frame 0 at the end (otherwise it stops on the last frame).
    pub fn set_looping(&mut self, looping: bool) {
        self.looping = looping;
    }

    /// Whether playback wraps to frame 0 at the end.
    pub fn is_looping(&self) -> bool {
        self.looping
    }

    /// Sets the speed, a multiple of real time, clamped to `0.05..=8`; a non-finite or
    /// non-positive value is taken as 1.
    pub fn set_speed(&mut self, speed: f64) {
        self.speed = if speed.is_finite() && speed > 0.0 {
            speed.clamp(MIN_SPEED, MAX_SPEED)
        } else {
            1.0
        };
    }

    /// The speed, a multiple of real time.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The frame to show: `0..available` (0 for an empty clip).
    pub fn frame(&self) -> usize {
        let last = self.available.saturating_sub(1);
        // The tolerance keeps a clock step of exactly k frames (0.1 s at 30 fps) on frame k
        // despite rounding in the seconds it is measured in.
        ((self.position_frames.max(0.0) + FRAME_TOLERANCE).floor() as usize).min(last)
    }

    /// Time of the frame shown, seconds from the start.
    pub fn time_s(&self) -> f64 {
        self.frame() as f64 / self.fps
    }

    /// Moves to `frame`, clamped to the clip (negative values give frame 0). Returns the frame.
    pub fn seek(&mut self, frame: i64) -> usize {
        let last = self.available.saturating_sub(1) as i64;
        self.position_frames = frame.clamp(0, last.max(0)) as f64;
        self.frame()
    }

    /// Pauses and moves `delta` frames from the frame shown, clamped to the clip (no wrapping).
    /// Returns the frame.
    pub fn step(&mut self, delta: i64) -> usize {
        self.pause();
        let here = i64::try_from(self.frame()).unwrap_or(i64::MAX);
        self.seek(here.saturating_add(delta))
    }

    /// Moves to the first frame; playing or paused stays as it was.
    pub fn first(&mut self) -> usize {
        self.seek(0)
    }

    /// Moves to the last frame; playing or paused stays as it was.
    pub fn last(&mut self) -> usize {
        self.seek(i64::MAX)
    }

    /// Reads the clock (`now_s`, seconds, any origin, non-decreasing) and returns the frame to
    /// show. While paused the clock is only noted, so resuming does not jump.
    pub fn advance(&mut self, now_s: f64) -> usize {
        let step = match self.last_clock_s {
            Some(last) if now_s.is_finite() => (now_s - last).clamp(0.0, MAX_STEP_S),
            _ => 0.0,
        };
        if now_s.is_finite() {
            self.last_clock_s = Some(now_s);
        }
        if self.playing && self.frame_count > 0 {
            let count = self.frame_count as f64;
            let next = self.position_frames + step * self.fps * self.speed;
            if self.available < self.frame_count {
                // Still being generated: wait at the last ready frame.
                self.position_frames = next.min(self.available.saturating_sub(1) as f64);
            } else if next < count {
                self.position_frames = next;
            } else if self.looping {
                self.position_frames = next % count;
            } else {
                self.position_frames = count - 1.0;
                self.playing = false;
            }
        }
        self.frame()
    }
}

/// What a key press does on the timeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimelineKey {
    /// Space: play or pause.
    TogglePlay,
    /// Left arrow: one frame back (pauses).
    StepBack,
    /// Right arrow: one frame on (pauses).
    StepForward,
    /// Home: the first frame.
    First,
    /// End: the last frame.
    Last,
}

impl TimelineKey {
    /// The action of a `KeyboardEvent.key` value, or `None` for keys the timeline ignores.
    /// Presses with Ctrl, Alt or Meta held are left to the browser.
    pub fn from_key(key: &str, with_modifier: bool) -> Option<Self> {
        if with_modifier {
            return None;
        }
        match key {
            " " | "Spacebar" => Some(Self::TogglePlay),
            "ArrowLeft" | "Left" => Some(Self::StepBack),
            "ArrowRight" | "Right" => Some(Self::StepForward),
            "Home" => Some(Self::First),
            "End" => Some(Self::Last),
            _ => None,
        }
    }

    /// Applies the action to `playback`; returns the frame to show.
    pub fn apply(self, playback: &mut Playback) -> usize {
        match self {
            Self::TogglePlay => {
                playback.toggle();
                playback.frame()
            }
            Self::StepBack => playback.step(-1),
            Self::StepForward => playback.step(1),
            Self::First => playback.first(),
            Self::Last => playback.last(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FPS: f64 = 30.0;

    fn playing(frames: usize) -> Playback {
        let mut p = Playback::new(frames, FPS);
        p.play();
        p.advance(100.0);
        p
    }

    #[test]
    fn the_frame_follows_the_clock_at_30_fps() {
        let mut p = playing(90);
        assert_eq!(p.frame(), 0);
        // 0.1 s is three frames; steps below the limit add up exactly.
        assert_eq!(p.advance(100.1), 3);
        assert_eq!(p.advance(100.2), 6);
        assert_eq!(p.advance(100.2 + 1.0 / 60.0), 6);
        assert_eq!(p.advance(100.2 + 2.0 / 60.0 + 1e-9), 7);
        assert!((p.time_s() - 7.0 / 30.0).abs() < 1e-12);
        assert!((p.duration_s() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn it_loops_back_to_the_start_past_the_last_frame() {
        let mut p = playing(10);
        // 10 frames are 1/3 s; walk past the end in small steps.
        let mut seen = Vec::new();
        for i in 1..=15 {
            seen.push(p.advance(100.0 + f64::from(i) / FPS + 1e-9));
        }
        assert_eq!(seen, [1, 2, 3, 4, 5, 6, 7, 8, 9, 0, 1, 2, 3, 4, 5]);
        assert!(p.is_playing());
    }

    #[test]
    fn without_looping_it_stops_on_the_last_frame_and_play_restarts() {
        let mut p = playing(10);
        p.set_looping(false);
        assert_eq!(p.advance(100.2), 6);
        assert_eq!(p.advance(100.4), 9);
        assert!(!p.is_playing());
        assert_eq!(p.advance(100.45), 9);
        p.play();
        assert_eq!(p.frame(), 0);
        assert!(p.is_playing());
    }

    #[test]
    fn pause_holds_the_frame_and_resuming_does_not_jump() {
        let mut p = playing(300);
        assert_eq!(p.advance(100.1), 3);
        p.pause();
        assert_eq!(p.advance(100.2), 3);
        assert_eq!(p.advance(105.0), 3);
        p.toggle();
        assert!(p.is_playing());
        // Only the time since resuming counts.
        assert_eq!(p.advance(105.1), 6);
    }

    #[test]
    fn a_long_gap_moves_on_by_at_most_the_step_limit() {
        let mut p = playing(300);
        let frame = p.advance(160.0);
        assert_eq!(frame, (MAX_STEP_S * FPS).floor() as usize);
        // A clock going backwards never moves the clip back.
        assert_eq!(p.advance(150.0), frame);
        assert_eq!(p.advance(f64::NAN), frame);
    }

    #[test]
    fn seek_clamps_to_the_clip_and_playing_continues_from_there() {
        let mut p = Playback::new(90, FPS);
        assert_eq!(p.seek(45), 45);
        assert_eq!(p.seek(-5), 0);
        assert_eq!(p.seek(1_000), 89);
        assert_eq!(p.seek(i64::MAX), 89);
        assert_eq!(p.seek(i64::MIN), 0);
        p.seek(30);
        // Paused: the clock does not move it.
        p.advance(1.0);
        assert_eq!(p.advance(2.0), 30);
        p.play();
        assert_eq!(p.advance(2.1), 33);
    }

    #[test]
    fn an_empty_clip_stays_on_frame_zero_and_never_plays() {
        let mut p = Playback::new(0, FPS);
        p.play();
        assert!(!p.is_playing());
        assert_eq!(p.seek(10), 0);
        p.advance(1.0);
        assert_eq!(p.advance(2.0), 0);
        assert_eq!(Playback::new(3, f64::NAN).duration_s(), 0.1);
    }

    #[test]
    fn speed_scales_the_clock_and_bad_speeds_fall_back() {
        for (speed, frames_in_a_second) in [(0.25, 7), (0.5, 15), (1.0, 30), (2.0, 60)] {
            let mut p = playing(300);
            p.set_speed(speed);
            assert_eq!(p.speed(), speed);
            // Ten steps of 0.1 s: one second of clock.
            let mut frame = 0;
            for i in 1..=10 {
                frame = p.advance(100.0 + f64::from(i) * 0.1);
            }
            assert_eq!(frame, frames_in_a_second, "speed {speed}");
        }
        let mut p = Playback::new(10, FPS);
        p.set_speed(f64::NAN);
        assert_eq!(p.speed(), 1.0);
        p.set_speed(-2.0);
        assert_eq!(p.speed(), 1.0);
        p.set_speed(100.0);
        assert_eq!(p.speed(), 8.0);
        p.set_speed(1e-6);
        assert_eq!(p.speed(), 0.05);
    }

    #[test]
    fn at_double_speed_a_clip_without_looping_stops_on_its_last_frame_in_half_the_time() {
        let mut p = playing(60);
        p.set_looping(false);
        p.set_speed(2.0);
        assert!(!p.is_looping());
        // 60 frames at 2x take one second.
        assert_eq!(p.advance(100.2), 12);
        assert_eq!(p.advance(100.4), 24);
        assert_eq!(p.advance(100.6), 36);
        assert_eq!(p.advance(100.8), 48);
        assert!(p.is_playing());
        assert_eq!(p.advance(101.0), 59);
        assert!(!p.is_playing());
        assert_eq!(p.advance(101.2), 59);
    }

    #[test]
    fn stepping_pauses_and_clamps_to_the_clip() {
        let mut p = playing(10);
        assert_eq!(p.advance(100.1), 3);
        assert_eq!(p.step(1), 4);
        assert!(!p.is_playing());
        assert_eq!(p.step(-1), 3);
        assert_eq!(p.step(-10), 0);
        assert_eq!(p.step(-1), 0);
        assert_eq!(p.step(100), 9);
        assert_eq!(p.step(1), 9);
        assert_eq!(p.step(i64::MAX), 9);
        assert_eq!(p.step(i64::MIN), 0);
        // Paused after stepping: the clock does not move it.
        assert_eq!(p.advance(101.0), 0);
        assert_eq!(Playback::new(0, FPS).step(1), 0);
    }

    #[test]
    fn first_and_last_keep_playing_or_paused() {
        let mut p = playing(10);
        assert_eq!(p.last(), 9);
        assert!(p.is_playing());
        assert_eq!(p.first(), 0);
        assert!(p.is_playing());
        p.pause();
        assert_eq!(p.last(), 9);
        assert!(!p.is_playing());
    }

    #[test]
    fn keys_map_to_timeline_actions() {
        assert_eq!(
            TimelineKey::from_key(" ", false),
            Some(TimelineKey::TogglePlay)
        );
        assert_eq!(
            TimelineKey::from_key("ArrowLeft", false),
            Some(TimelineKey::StepBack)
        );
        assert_eq!(
            TimelineKey::from_key("ArrowRight", false),
            Some(TimelineKey::StepForward)
        );
        assert_eq!(
            TimelineKey::from_key("Home", false),
            Some(TimelineKey::First)
        );
        assert_eq!(TimelineKey::from_key("End", false), Some(TimelineKey::Last));
        assert_eq!(TimelineKey::from_key("ArrowRight", true), None);
        assert_eq!(TimelineKey::from_key("a", false), None);
        assert_eq!(TimelineKey::from_key("ArrowUp", false), None);

        let mut p = Playback::new(20, FPS);
        assert_eq!(TimelineKey::Last.apply(&mut p), 19);
        assert_eq!(TimelineKey::StepBack.apply(&mut p), 18);
        assert_eq!(TimelineKey::First.apply(&mut p), 0);
        assert_eq!(TimelineKey::StepForward.apply(&mut p), 1);
        assert_eq!(TimelineKey::TogglePlay.apply(&mut p), 1);
        assert!(p.is_playing());
        TimelineKey::TogglePlay.apply(&mut p);
        assert!(!p.is_playing());
    }

    #[test]
    fn a_clip_still_being_generated_plays_up_to_its_last_ready_frame_and_then_on() {
        let mut p = Playback::new(90, FPS);
        p.set_available(10);
        assert_eq!(p.available(), 10);
        p.play();
        p.advance(0.0);
        // Two seconds of clock: the playhead waits at frame 9 (no wrap, still playing).
        for i in 1..=8 {
            p.advance(f64::from(i) * 0.25);
        }
        assert_eq!(p.frame(), 9);
        assert!(p.is_playing());
        assert_eq!(p.seek(50), 9, "seeking stops at the ready frames");
        // More frames arrive: it plays on from where it waited.
        p.set_available(40);
        p.advance(2.0 + 0.1);
        assert_eq!(p.frame(), 12);
        // Complete: it loops again.
        p.set_available(1000);
        assert_eq!(p.available(), 90);
        assert_eq!(p.seek(89), 89);
        p.advance(2.2);
        assert_eq!(p.frame(), 2);
        // Fewer frames than the playhead (a new run): the playhead comes back.
        p.seek(60);
        p.set_available(5);
        assert_eq!(p.frame(), 4);
    }
}
