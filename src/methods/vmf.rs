//! PLACEHOLDER: to be written.
use super::{Evaluator, Method, MethodEntry, MethodInfo, MethodSettings};
use glam::Vec3;
use std::sync::Arc;
pub static INFO: MethodInfo = MethodInfo {
    id: "vmf",
    name: "vmf",
    source: include_str!("vmf.rs"),
};
pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Todo),
};
pub struct Todo;
impl Method for Todo {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        3
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        out.copy_from_slice(&n.to_array());
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        unimplemented!()
    }
}
