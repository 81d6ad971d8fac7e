//! Playback frame statistics: how long the page works on each presented frame and how far apart
//! the presents are, over a window of recent frames while a motion plays. The page writes the
//! summary to `data-frame-stats`; the browser benchmark reads it.

/// Frames summarised at a time.
pub const WINDOW: usize = 120;

/// Per-frame samples of the current window.
#[derive(Debug, Default, Clone)]
pub struct FrameStats {
    work_ms: Vec<f64>,
    interval_ms: Vec<f64>,
    windows: u32,
}

/// One window's summary, milliseconds.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSummary {
    /// Frames in the window.
    pub frames: usize,
    /// The page's work per presented frame (advance, skin upload, draw submission).
    pub work_ms_p50: f64,
    pub work_ms_p95: f64,
    pub work_ms_max: f64,
    /// Time between consecutive presents.
    pub interval_ms_p50: f64,
    pub interval_ms_p95: f64,
    /// Presents per second over the window: 1000 / mean interval.
    pub fps: f64,
    /// Windows summarised so far, this one included.
    pub window: u32,
}

impl FrameSummary {
    /// The summary as one JSON object, times rounded to microseconds.
    pub fn to_json(&self) -> String {
        let us = |ms: f64| (ms * 1000.0).round() / 1000.0;
        serde_json::json!({
            "frames": self.frames,
            "work_ms_p50": us(self.work_ms_p50),
            "work_ms_p95": us(self.work_ms_p95),
            "work_ms_max": us(self.work_ms_max),
            "interval_ms_p50": us(self.interval_ms_p50),
            "interval_ms_p95": us(self.interval_ms_p95),
            "fps": (self.fps * 10.0).round() / 10.0,
            "window": self.window,
        })
        .to_string()
    }
}

impl FrameStats {
    /// Records a presented frame: `work_ms` of page work for it, `interval_ms` since the
    /// previous present. Non-finite or negative samples are dropped. Returns the window's
    /// summary when this frame completes one (and starts the next).
    pub fn record(&mut self, work_ms: f64, interval_ms: f64) -> Option<FrameSummary> {
        if !(work_ms.is_finite() && interval_ms.is_finite() && work_ms >= 0.0 && interval_ms > 0.0)
        {
            return None;
        }
        self.work_ms.push(work_ms);
        self.interval_ms.push(interval_ms);
        if self.work_ms.len() < WINDOW {
            return None;
        }
        self.windows = self.windows.saturating_add(1);
        let summary = summarise(&mut self.work_ms, &mut self.interval_ms, self.windows);
        self.work_ms.clear();
        self.interval_ms.clear();
        summary
    }

    /// Forgets a partial window (playback paused or a new motion): intervals across a pause
    /// are not frame times.
    pub fn reset(&mut self) {
        self.work_ms.clear();
        self.interval_ms.clear();
    }
}

fn summarise(work: &mut [f64], interval: &mut [f64], window: u32) -> Option<FrameSummary> {
    if work.is_empty() || interval.is_empty() {
        return None;
    }
    work.sort_by(f64::total_cmp);
    interval.sort_by(f64::total_cmp);
    let mean_interval = interval.iter().sum::<f64>() / interval.len() as f64;
    Some(FrameSummary {
        frames: work.len(),
        work_ms_p50: quantile(work, 0.5),
        work_ms_p95: quantile(work, 0.95),
        work_ms_max: work.last().copied().unwrap_or(0.0),
        interval_ms_p50: quantile(interval, 0.5),
        interval_ms_p95: quantile(interval, 0.95),
        fps: 1000.0 / mean_interval,
        window,
    })
}

/// The `q` quantile of sorted `xs` (nearest rank).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let rank = ((q * xs.len() as f64).ceil() as usize).clamp(1, xs.len());
    xs.get(rank - 1).copied().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_of_frames_gives_its_quantiles_and_rate() {
        let mut stats = FrameStats::default();
        let mut out = None;
        for i in 0..WINDOW {
            // Work 1..=120 µs·10; presents 16 ms apart except every tenth at 33 ms.
            let interval = if i % 10 == 9 { 33.0 } else { 16.0 };
            out = stats.record((i + 1) as f64 * 0.01, interval);
            if i + 1 < WINDOW {
                assert!(out.is_none());
            }
        }
        let s = out.expect("a full window");
        assert_eq!(s.frames, WINDOW);
        assert!((s.work_ms_p50 - 0.60).abs() < 1e-9, "{s:?}");
        assert!((s.work_ms_p95 - 1.14).abs() < 1e-9, "{s:?}");
        assert!((s.work_ms_max - 1.20).abs() < 1e-9);
        assert_eq!(s.interval_ms_p50, 16.0);
        assert_eq!(s.interval_ms_p95, 33.0);
        let mean = (108.0 * 16.0 + 12.0 * 33.0) / 120.0;
        assert!((s.fps - 1000.0 / mean).abs() < 1e-9);
        assert_eq!(s.window, 1);
        let json: serde_json::Value = serde_json::from_str(&s.to_json()).expect("JSON");
        assert_eq!(json["frames"], WINDOW);
        assert_eq!(json["work_ms_p95"], 1.14);
        assert_eq!(json["interval_ms_p95"], 33.0);
        // The next window starts empty.
        assert!(stats.record(1.0, 16.0).is_none());
    }

    #[test]
    fn bad_samples_and_pauses_do_not_count() {
        let mut stats = FrameStats::default();
        assert!(stats.record(f64::NAN, 16.0).is_none());
        assert!(stats.record(1.0, 0.0).is_none());
        assert!(stats.record(-1.0, 16.0).is_none());
        for _ in 0..WINDOW - 1 {
            assert!(stats.record(1.0, 16.0).is_none());
        }
        stats.reset();
        // After the reset a whole window is needed again.
        for _ in 0..WINDOW - 1 {
            assert!(stats.record(2.0, 20.0).is_none());
        }
        let s = stats.record(2.0, 20.0).expect("a full window");
        assert_eq!((s.work_ms_p50, s.interval_ms_p50, s.window), (2.0, 20.0, 1));
    }
}
