//! Scene descriptions and the event simulator.
//!
//! A [`Scene`] (parsed from TOML, see `SCENE.md`) describes textured planes,
//! a camera and its motion. [`simulate`] renders the scene at `rate_hz`,
//! emits events where a pixel's log intensity crosses the contrast threshold
//! (as ESIM does, with timestamps interpolated between frames), and computes
//! the ground-truth depth of the reference view on the DSI's virtual-camera
//! grid. [`write_dataset`] writes it all in the Event Camera Dataset's formats.

mod config;
mod math;
mod render;
mod sim;
mod texture;

pub use config::{
    CameraSpec, DsiSpec, EventSpec, Keyframe, Motion, OrientationSpec, PlaneSpec, RenderSpec, Scene, SceneDiagnostic,
    SceneError, TextureSpec, TrajectorySpec,
};
pub use math::look_at;
pub use render::{Renderer, View};
pub use sim::{
    dataset_files, depth_png, scene_info_json, simulate, simulate_with_progress, write_dataset, SimOutput, SimStats,
    DATASET_FILES,
};
pub use texture::Texture;
