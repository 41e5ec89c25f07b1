//! Timing of one pane's radiance pass on the GPU: with timestamp queries written at the
//! compute pass's beginning and end, where the device has them (`TIMESTAMP_QUERY`), or
//! else the wall time of
//! the submitted-and-waited pass. Either way the pass runs once to warm up, then again
//! until at least [`MIN_RUNS`] runs and [`MIN_SECONDS`] of them have passed (at most
//! [`MAX_RUNS`]), and the median is reported with the spread of the runs. Stamps that
//! cannot be the pass's time (far below the wall time of its wait: [`plausible`]) are
//! not used: that pass is timed by the wall clock and says so.

use crate::desc::PaneDesc;
use crate::renderer::GpuRenderer;
use web_time::Instant;

/// The features timestamps need; asked for where the adapter offers them.
pub fn timing_features() -> wgpu::Features {
    wgpu::Features::TIMESTAMP_QUERY
}

pub const MIN_RUNS: usize = 3;
pub const MAX_RUNS: usize = 50;
pub const MIN_SECONDS: f64 = 0.25;

/// What measured a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Clock {
    /// GPU timestamps at the compute pass's beginning and end (the device's own clock).
    Timestamps,
    /// Host wall time from submission to completion (includes submission and wait).
    WallClock,
}

impl Clock {
    pub fn name(self) -> &'static str {
        match self {
            Clock::Timestamps => "GPU timestamp queries",
            Clock::WallClock => "wall time of submitted-and-waited passes",
        }
    }
}

/// One pass's time.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PassTime {
    /// Median over the runs, seconds.
    pub seconds: f64,
    /// Fastest and slowest run, seconds.
    pub min_seconds: f64,
    pub max_seconds: f64,
    /// Median wall time of the submitted-and-waited runs, whatever the clock.
    pub wall_seconds: f64,
    pub runs: usize,
    pub clock: Clock,
}

/// The clock this device can time with (a pass whose stamps are not plausible is timed
/// by the wall clock all the same: [`plausible`]).
pub fn clock_of(device: &wgpu::Device) -> Clock {
    if device.features().contains(timing_features()) {
        Clock::Timestamps
    } else {
        Clock::WallClock
    }
}

impl GpuRenderer {
    /// Time pane `pane`'s radiance pass for `desc` (the display pass is not counted);
    /// None when nothing is drawn (no surface, or a method without a pyramid).
    pub fn time_radiance(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pane: usize,
        desc: &PaneDesc,
    ) -> Option<PassTime> {
        let stamps = (clock_of(device) == Clock::Timestamps).then(|| Stamps::new(device));
        let run = |r: &mut GpuRenderer| -> Option<(f64, Option<f64>)> {
            let mut enc = device.create_command_encoder(&Default::default());
            let set = stamps.as_ref().map(|s| &s.set);
            if !r.render_radiance(device, queue, &mut enc, pane, desc, set) {
                return None;
            }
            if let Some(s) = &stamps {
                s.resolve(&mut enc);
            }
            let t = Instant::now();
            queue.submit([enc.finish()]);
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            let wall = t.elapsed().as_secs_f64();
            Some((wall, stamps.as_ref().map(|s| s.read(device, queue))))
        };
        run(self)?;
        let mut walls = Vec::new();
        let mut stamped = Vec::new();
        let start = Instant::now();
        while walls.len() < MAX_RUNS
            && (walls.len() < MIN_RUNS || start.elapsed().as_secs_f64() < MIN_SECONDS)
        {
            let (w, s) = run(self)?;
            walls.push(w);
            stamped.extend(s);
        }
        let wall = Spread::of(&mut walls);
        let stamps = (!stamped.is_empty()).then(|| Spread::of(&mut stamped));
        let (t, clock) = match stamps {
            Some(s) if plausible(s.median, wall.median) => (s, Clock::Timestamps),
            _ => (wall, Clock::WallClock),
        };
        Some(PassTime {
            seconds: t.median,
            min_seconds: t.min,
            max_seconds: t.max,
            wall_seconds: wall.median,
            runs: walls.len(),
            clock,
        })
    }
}

/// Median and range of some runs.
#[derive(Clone, Copy)]
struct Spread {
    median: f64,
    min: f64,
    max: f64,
}

impl Spread {
    fn of(v: &mut [f64]) -> Spread {
        v.sort_by(|a, b| a.total_cmp(b));
        Spread {
            median: v[v.len() / 2],
            min: v[0],
            max: v[v.len() - 1],
        }
    }
}

/// Whether a pass's stamped time can be its time, given the wall time of its
/// submission and wait: within it, and not a sliver of a long wait (more than
/// [`WAIT_OVERHEAD`] beyond the stamped time is not submission overhead but work the
/// stamps missed; lavapipe's stamps miss the method passes' work, for one).
pub fn plausible(stamped: f64, wall: f64) -> bool {
    stamped > 0.0 && stamped <= wall * 1.05 + 1e-4 && wall - stamped <= WAIT_OVERHEAD.max(stamped)
}

/// The most a submission and its wait add to a pass, seconds.
pub const WAIT_OVERHEAD: f64 = 2e-3;

/// Two timestamps, their resolve buffer and a buffer to read them from.
struct Stamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
}

impl Stamps {
    fn new(device: &wgpu::Device) -> Stamps {
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Stamps {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: buffer(
                "timestamps resolved",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "timestamps read",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
        }
    }

    fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16);
    }

    /// Seconds between the two stamps of the last submission (waited for).
    fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> f64 {
        let slice = self.read.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        let ticks = {
            let data = slice.get_mapped_range().expect("mapped after the wait");
            let t: &[u64] = bytemuck::cast_slice(&data);
            t[1].saturating_sub(t[0])
        };
        self.read.unmap();
        ticks as f64 * queue.get_timestamp_period() as f64 * 1e-9
    }
}

#[cfg(test)]
mod tests {
    /// Stamps within the wall time and not a sliver of a long wait are the pass's time;
    /// lavapipe's measured method pass (60 us stamped, 12 ms waited) is not.
    #[test]
    fn implausible_stamps_are_refused() {
        assert!(super::plausible(7.3e-4, 8.9e-4));
        assert!(super::plausible(0.05, 0.0512));
        assert!(!super::plausible(6e-5, 0.012));
        assert!(!super::plausible(0.02, 0.01));
        assert!(!super::plausible(0.0, 0.01));
    }
}
