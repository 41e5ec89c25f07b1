//! Background work: one thread per kind of job (bake, render, plot, inspect), each fed
//! through a single-slot mailbox so that a newer request replaces an older one that has
//! not started yet, and a running job can see that it has been superseded and stop.
//! Results come back through a channel; the UI polls it once per frame and never waits.

pub mod compute;
pub mod converge;
pub mod data;
pub mod mesh;
pub mod parallax;
pub mod parallax_panes;
pub mod shadows;
pub mod shape;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
#[cfg(not(target_arch = "wasm32"))]
use std::sync::mpsc::{Receiver, Sender, channel};
#[cfg(not(target_arch = "wasm32"))]
use std::sync::{Condvar, Mutex};

/// What a running job can ask: has a newer request arrived?
#[derive(Clone)]
pub struct Token {
    generation: u64,
    latest: Arc<AtomicU64>,
}

impl Token {
    pub fn superseded(&self) -> bool {
        self.latest.load(Ordering::Relaxed) != self.generation
    }

    /// A token of a job run outside any worker: never superseded.
    #[cfg(test)]
    pub fn fresh() -> Token {
        Token {
            generation: 0,
            latest: Arc::new(AtomicU64::new(0)),
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
struct Slot<Q> {
    request: Mutex<(Option<(u64, Q)>, bool)>,
    wake: Condvar,
}

/// A background thread that runs the latest request it was given.
#[cfg(not(target_arch = "wasm32"))]
pub struct Worker<Q: Send + 'static, R: Send + 'static> {
    slot: Arc<Slot<Q>>,
    latest: Arc<AtomicU64>,
    results: Receiver<(u64, R)>,
    /// Generation of the request whose result has not come back yet (None = idle).
    pending: Option<u64>,
    thread: Option<std::thread::JoinHandle<()>>,
}

#[cfg(not(target_arch = "wasm32"))]
impl<Q: Send + 'static, R: Send + 'static> Worker<Q, R> {
    /// `run` computes a result; it returns None when it gave up because it was superseded.
    /// `notify` is called after every result (to wake the UI).
    pub fn new(
        name: &str,
        mut run: impl FnMut(Q, &Token) -> Option<R> + Send + 'static,
        notify: impl Fn() + Send + 'static,
    ) -> Self {
        let slot = Arc::new(Slot {
            request: Mutex::new((None, false)),
            wake: Condvar::new(),
        });
        let latest = Arc::new(AtomicU64::new(0));
        let (tx, results): (Sender<(u64, R)>, _) = channel();
        let (s, l) = (slot.clone(), latest.clone());
        let thread = std::thread::Builder::new()
            .name(name.to_string())
            .spawn(move || {
                loop {
                    let (generation, q) = {
                        let mut g = s.request.lock().unwrap();
                        loop {
                            if g.1 {
                                return;
                            }
                            if let Some(r) = g.0.take() {
                                break r;
                            }
                            g = s.wake.wait(g).unwrap();
                        }
                    };
                    let token = Token {
                        generation,
                        latest: l.clone(),
                    };
                    if let Some(r) = run(q, &token) {
                        if tx.send((generation, r)).is_err() {
                            return;
                        }
                        notify();
                    }
                }
            })
            .expect("cannot start a background thread");
        Worker {
            slot,
            latest,
            results,
            pending: None,
            thread: Some(thread),
        }
    }

    /// Replace any waiting request with this one; a running one sees it is superseded.
    pub fn submit(&mut self, q: Q) {
        let generation = self.latest.fetch_add(1, Ordering::Relaxed) + 1;
        self.pending = Some(generation);
        let mut g = self.slot.request.lock().unwrap();
        g.0 = Some((generation, q));
        self.slot.wake.notify_one();
    }

    /// The result of the latest request, once it is there (older results are dropped).
    pub fn poll(&mut self) -> Option<R> {
        let mut out = None;
        while let Ok((generation, r)) = self.results.try_recv() {
            if Some(generation) == self.pending {
                self.pending = None;
                out = Some(r);
            }
        }
        out
    }

    /// A request is waiting or running.
    pub fn busy(&self) -> bool {
        self.pending.is_some()
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl<Q: Send + 'static, R: Send + 'static> Drop for Worker<Q, R> {
    fn drop(&mut self) {
        // Supersede whatever runs, and stop the thread once it is done.
        self.latest.fetch_add(1, Ordering::Relaxed);
        {
            let mut g = self.slot.request.lock().unwrap();
            g.1 = true;
            self.slot.wake.notify_one();
        }
        if let Some(t) = self.thread.take() {
            // A job checks its token often; do not wait for one that is stuck.
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}

/// The web build's worker: a browser page's wasm32 has no threads, so the latest request
/// runs on the UI's thread when the UI polls for it. The jobs of one frame share
/// [`FRAME_JOBS`]: once they have taken it, the rest wait for the next frame (which they
/// ask for), so that the page stays responsive while a job's work comes in small pieces
/// (one method's bake, one batch of the reference).
#[cfg(target_arch = "wasm32")]
pub struct Worker<Q: Send + 'static, R: Send + 'static> {
    /// This worker among the page's (for [`FIRST_IN_LINE`]).
    id: u64,
    name: String,
    run: Box<dyn FnMut(Q, &Token) -> Option<R>>,
    notify: Box<dyn Fn()>,
    request: Option<(u64, Q)>,
    latest: Arc<AtomicU64>,
    /// Generation of the request whose result has not come back yet (None = idle).
    pending: Option<u64>,
}

/// The web build: how long the jobs of one frame may run before the others wait for the
/// next frame (a frame at about 30 fps, with the UI's own time).
#[cfg(target_arch = "wasm32")]
pub const FRAME_JOBS: std::time::Duration = std::time::Duration::from_millis(25);

/// The web build: a job that runs this long is written to the page's console.
#[cfg(target_arch = "wasm32")]
const LONG_JOB: std::time::Duration = std::time::Duration::from_millis(500);

#[cfg(target_arch = "wasm32")]
thread_local! {
    /// The time the jobs have run in this frame.
    static JOBS_THIS_FRAME: std::cell::Cell<std::time::Duration> =
        const { std::cell::Cell::new(std::time::Duration::ZERO) };
    /// The frames so far.
    static FRAME: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    /// A worker that had no time left in a frame, and the frame it was told so: it goes
    /// first, and the others wait for it (a job that fills every frame, the reference,
    /// must not starve the others). Forgotten after [`LINE_FRAMES`] frames, should that
    /// worker no longer be polled.
    static FIRST_IN_LINE: std::cell::Cell<Option<(u64, u64)>> = const { std::cell::Cell::new(None) };
    static NEXT_ID: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

#[cfg(target_arch = "wasm32")]
const LINE_FRAMES: u64 = 8;

/// The web build: a new frame begins (its jobs have the whole of [`FRAME_JOBS`]).
#[cfg(target_arch = "wasm32")]
pub fn frame_begins() {
    JOBS_THIS_FRAME.set(std::time::Duration::ZERO);
    FRAME.set(FRAME.get() + 1);
    if FIRST_IN_LINE
        .get()
        .is_some_and(|(_, f)| FRAME.get() > f + LINE_FRAMES)
    {
        FIRST_IN_LINE.set(None);
    }
}

#[cfg(target_arch = "wasm32")]
impl<Q: Send + 'static, R: Send + 'static> Worker<Q, R> {
    /// As the desktop's; `notify` asks for the frame that runs a job this one had no time for.
    pub fn new(
        name: &str,
        run: impl FnMut(Q, &Token) -> Option<R> + Send + 'static,
        notify: impl Fn() + Send + 'static,
    ) -> Self {
        NEXT_ID.set(NEXT_ID.get() + 1);
        Worker {
            id: NEXT_ID.get(),
            name: name.to_string(),
            run: Box::new(run),
            notify: Box::new(notify),
            request: None,
            latest: Arc::new(AtomicU64::new(0)),
            pending: None,
        }
    }

    /// Replace any waiting request with this one.
    pub fn submit(&mut self, q: Q) {
        let generation = self.latest.fetch_add(1, Ordering::Relaxed) + 1;
        self.pending = Some(generation);
        self.request = Some((generation, q));
        (self.notify)();
    }

    /// Runs the waiting request, if any and if this frame's jobs have time left, and
    /// returns its result.
    pub fn poll(&mut self) -> Option<R> {
        if self.request.is_none() {
            return None;
        }
        let line = FIRST_IN_LINE.get();
        let behind = line.is_some_and(|(id, _)| id != self.id);
        if JOBS_THIS_FRAME.get() >= FRAME_JOBS || behind {
            if line.is_none() {
                FIRST_IN_LINE.set(Some((self.id, FRAME.get())));
            }
            (self.notify)();
            return None;
        }
        if line.is_some() {
            FIRST_IN_LINE.set(None);
        }
        let (generation, q) = self.request.take()?;
        let token = Token {
            generation,
            latest: self.latest.clone(),
        };
        let t = web_time::Instant::now();
        let r = (self.run)(q, &token);
        let took = t.elapsed();
        JOBS_THIS_FRAME.set(JOBS_THIS_FRAME.get() + took);
        // A job that holds the page for long says so (docs/web.md: what takes long).
        if took >= LONG_JOB {
            let line = format!(
                "ndfscope: the {} job took {} ms",
                self.name,
                took.as_millis()
            );
            web_sys::console::info_1(&line.into());
        }
        if Some(generation) == self.pending {
            self.pending = None;
        }
        r
    }

    /// A request is waiting.
    pub fn busy(&self) -> bool {
        self.pending.is_some()
    }
}

/// Stop a window's job that nothing wants any more (its window closed): dropping the
/// worker supersedes the job (it stops at its next stage), and forgetting what was asked
/// makes the window ask again when it is wanted. True when it stopped one.
pub fn stop_unwanted<Q: Send + 'static, R: Send + 'static, K>(
    wanted: bool,
    worker: &mut Option<Worker<Q, R>>,
    submitted: &mut Option<K>,
) -> bool {
    if wanted || !worker.as_ref().is_some_and(|w| w.busy()) {
        return false;
    }
    *worker = None;
    *submitted = None;
    true
}

/// Run `f`, turning a panic into an error message (a method that cannot evaluate must
/// not take the app down).
pub fn guarded<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|e| {
        let msg = e
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| e.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown failure".into());
        format!("{what}: {msg}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latest_request_wins() {
        let mut w: Worker<u32, u32> = Worker::new(
            "test",
            |q, t| {
                std::thread::sleep(std::time::Duration::from_millis(20));
                (!t.superseded()).then_some(q * 2)
            },
            || {},
        );
        for q in 0..5 {
            w.submit(q);
        }
        let start = web_time::Instant::now();
        let r = loop {
            if let Some(r) = w.poll() {
                break r;
            }
            assert!(start.elapsed().as_secs() < 10);
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        assert_eq!(r, 8);
        assert!(!w.busy());
    }

    #[test]
    fn panics_become_messages() {
        let r: Result<(), String> = guarded("m", || panic!("boom"));
        assert_eq!(r.unwrap_err(), "m: boom");
    }
}
