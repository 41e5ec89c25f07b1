//! What a part of the app asks the app to do, carried out by NdfApp after the panels are
//! drawn.

use ndfscope_core::map::MapSpec;
use std::path::PathBuf;

/// What a part of the app asks the app to do (carried out after the panels are drawn).
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Load this map (file or builtin).
    Open(MapSpec),
    /// Load a file with the current options (open dialog, drop, recent list).
    OpenPath(PathBuf),
    OpenDialog,
    /// Choose a glTF mesh for the perspective view's shape (a file dialog).
    OpenMeshDialog,
    /// Open the shown mesh's own normal texture as the map.
    UseMeshTexture,
    /// Choose a colour map for the current map file (a file dialog).
    PickColourMap,
    /// Choose a roughness map for the current map file (a file dialog).
    PickRoughnessMap,
    /// Choose a file of heights and open it as a height map (a file dialog).
    PickHeightMap,
    /// Go this many MIP levels coarser (negative: finer).
    StepLevel(isize),
    /// Re-read the current map (its options changed).
    Reload,
    /// Re-bake the current map (the method settings changed).
    Rebake,
    SavePng,
    SaveExr,
    /// Open the "Export for engine" window.
    ExportEngine,
    Status {
        text: String,
        error: bool,
    },
    /// Inspect the texel at this level-0 position and level.
    Select {
        pos: [f32; 2],
        level: usize,
    },
    /// Show this method's explanation (index into METHODS).
    MethodInfo(usize),
    /// Go to this step of the lessons (windows/lessons.rs).
    Lesson(usize),
    /// Pan and zoom the panes (screen points, `ppp` pixels per point).
    Navigate {
        drag: egui::Vec2,
        scroll: f32,
        ppp: f32,
    },
}
