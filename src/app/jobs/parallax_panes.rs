//! The relief the texel-aligned panes are drawn under when the side panel's parallax
//! choice is not `none` (`View::TexelAlignedParallax`): the map's heights read as the
//! Parallax window reads them ([`Heights::of_map`], which can integrate the normals:
//! seconds on a big map), times the Parallax window's relief factor ([`Relief`]), made
//! in the background once per map and factor. The GPU panes upload it
//! (`GpuPanes::sync_parallax`).

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::DataId;
use crate::app::jobs::{Token, Worker, guarded};
use ndfscope_core::map::MapSpec;
use ndfscope_core::measure::parallax::Relief;
use ndfscope_core::render::Prepared;
use ndfscope_core::shadows::Heights;
use std::sync::Arc;

/// What the relief depends on: the map and the relief factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReliefKey {
    pub map: DataId,
    pub factor: f32,
}

struct Request {
    key: ReliefKey,
    spec: MapSpec,
    prepared: Arc<Prepared>,
}

/// The relief made for a key, or why there is none.
type Outcome = (ReliefKey, Result<Arc<Relief>, String>);

/// The job's cache: the last map's heights (a new factor only scales them).
#[derive(Default)]
struct Cache {
    heights: Option<(DataId, Arc<Heights>)>,
}

fn run(q: Request, cache: &mut Cache, token: &Token) -> Option<Outcome> {
    if cache.heights.as_ref().map(|h| h.0) != Some(q.key.map) {
        let h = guarded("heights", || {
            Heights::of_map(&q.spec.spec, &q.spec.options, &q.prepared.map)
        });
        match h {
            Ok(Ok(h)) => cache.heights = Some((q.key.map, Arc::new(h))),
            Ok(Err(e)) => return Some((q.key, Err(e.to_string()))),
            Err(e) => return Some((q.key, Err(e))),
        }
    }
    if token.superseded() {
        return None;
    }
    let heights = cache.heights.as_ref().expect("read above").1.clone();
    let relief = guarded("the relief", || {
        Relief::new((*heights).clone(), q.key.factor)
    });
    Some((q.key, relief.map(Arc::new)))
}

/// The panes' relief and its job.
#[derive(Default)]
pub struct PanesRelief {
    worker: Option<Worker<Request, Outcome>>,
    submitted: Option<ReliefKey>,
    /// The last relief made, or why it could not be.
    pub result: Option<Outcome>,
}

impl PanesRelief {
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Take a relief that came.
    pub fn poll(&mut self) {
        if let Some(r) = self.worker.as_mut().and_then(|w| w.poll()) {
            self.result = Some(r);
        }
    }

    /// The relief of `key`, once made (an error: why it could not be).
    pub fn of(&self, key: &ReliefKey) -> Option<Result<&Arc<Relief>, &str>> {
        match &self.result {
            Some((k, r)) if k == key => Some(r.as_ref().map_err(|e| e.as_str())),
            _ => None,
        }
    }

    /// Ask for the relief of loaded map `l` at relief factor `factor` (once per key).
    pub fn request(&mut self, ctx: &egui::Context, l: &Loaded, factor: f32) {
        let key = ReliefKey {
            map: l.map_id,
            factor,
        };
        if self.submitted == Some(key) {
            return;
        }
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            let mut cache = Cache::default();
            Worker::new(
                "parallax-panes",
                move |q, t| run(q, &mut cache, t),
                move || c.request_repaint(),
            )
        });
        self.submitted = Some(key);
        worker.submit(Request {
            key,
            spec: l.spec.clone(),
            prepared: l.prepared.clone(),
        });
    }
}
