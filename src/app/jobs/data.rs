//! The plain data the jobs and the panes share: names of computed data, what a pane
//! shows, a job's progress, and the shadows the panes are drawn with.

use ndfscope_core::methods::METHODS;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Progress of the running bake, read by the UI every frame.
#[derive(Default)]
pub struct Progress {
    pub fraction: AtomicU32,
    pub text: Mutex<String>,
}

impl Progress {
    pub fn set(&self, text: &str, f: f32) {
        self.fraction.store(f.to_bits(), Ordering::Relaxed);
        *self.text.lock().unwrap() = text.to_string();
    }
    pub fn get(&self) -> (String, f32) {
        (
            self.text.lock().unwrap().clone(),
            f32::from_bits(self.fraction.load(Ordering::Relaxed)),
        )
    }
}

/// Names one piece of computed data (a loaded map, a bake) for as long as the app runs:
/// a fresh number for each, never reused, so a cache keyed by it cannot mistake new data
/// for old (an address could be reused once the old data is dropped).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DataId(u64);

impl DataId {
    pub fn fresh() -> DataId {
        static NEXT: AtomicU64 = AtomicU64::new(1);
        DataId(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

/// What a pane shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Source {
    /// Index into METHODS.
    Method(usize),
    GroundTruth,
}

impl Source {
    /// The METHODS index of a method's pane.
    pub fn method(self) -> Option<usize> {
        match self {
            Source::Method(i) => Some(i),
            Source::GroundTruth => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Source::Method(i) => METHODS[i].info.name,
            Source::GroundTruth => "Supersampled (ground truth)",
        }
    }
}

/// What the panes show shadows with: the texel-aligned panes multiply by these, for one
/// level and light; the perspective view renders the shadowed surface.
pub struct PaneShadows {
    /// Fresh for every set (the render cache is keyed by it).
    pub id: DataId,
    pub level: usize,
    /// GT_k, the shadowed ground truth (RGB).
    pub truth: Arc<Planes>,
    /// Per METHODS index: the visibility V^_k its pane multiplies by.
    pub vis: Vec<Arc<Planes>>,
    /// Per METHODS index: the visibility method's id.
    pub vis_ids: Vec<&'static str>,
    /// The perspective view's shadowed surface (every pane with the every-pane method).
    pub perspective: Option<(DataId, Arc<Prepared>)>,
    /// V_x of every level-0 texel under the light (row-major), which the GPU's ground
    /// truth shades with.
    pub visibility: Arc<Vec<f32>>,
    /// The perspective view's shadowed surface of each visibility method its panes use
    /// (the every-pane one first): a pane renders the one of its own method.
    pub surfaces: Vec<(&'static str, DataId, Arc<Prepared>)>,
}

impl PaneShadows {
    /// The perspective view's shadowed surface of the pane of METHODS index `i` (its own
    /// visibility method's), when it is made.
    pub fn surface_of(&self, i: usize) -> Option<&Arc<Prepared>> {
        let id = self.vis_ids.get(i)?;
        self.surfaces.iter().find(|s| s.0 == *id).map(|s| &s.2)
    }
}
