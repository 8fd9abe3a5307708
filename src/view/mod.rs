//! One self-contained HTML page of an arm: its geometry, centres of mass,
//! equivalent-inertia boxes, frames and joint axes, drawn by our own small
//! WebGL2 renderer (`src/view/js/`, embedded with `include_str!`), with what
//! a check found beside it: lint's findings on their links, a diff's two
//! readings, a simulated motion with its plots, the paper's report.
//!
//! The page loads nothing: its Content-Security-Policy forbids every
//! request, the scene is JSON in the page, meshes are base64 float32
//! decimated to [`crate::view::mesh::TRIANGLE_BUDGET`] triangles. Building a page
//! refuses any non-finite number ([`crate::view::ViewError::NotFinite`]) before the
//! caller writes anything.
//!
//! ```
//! # use armcheck::{ArmModel, LoadOptions, view::{Page, PageKind, SceneBuilder, UrdfText}, nalgebra::DVector};
//! let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
//! let mut scenes = SceneBuilder::new(Vec::new());
//! let q = DVector::from_vec(vec![0.3, -0.5, 1.2]);
//! let urdf = UrdfText { text: armcheck::paper::ARM_URDF.into(), source: "arm".into(), base: "".into() };
//! let scene = scenes.arm(&urdf, &arm, &q, false)?;
//! let html = Page::new(PageKind::View, "the paper's arm", scenes, vec![scene]).html()?;
//! // Every request is forbidden; the one URI in the page is SVG's namespace, an identifier.
//! assert!(html.starts_with("<!DOCTYPE html>") && html.contains("default-src 'none'"));
//! let rest = html.replace("http://www.w3.org/2000/svg", "");
//! assert!(!rest.contains("http://") && !rest.contains("https://"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod mesh;
mod page;
mod pages;
mod scene;

pub use page::{Camera, DiffBody, Page, PageFinding, PageKind, Plot, Series};
pub use pages::{
    MOTION_FRAMES, diff_page, identify_page, lint_page, log_check_page, motion_page, report_page,
    view_page,
};
#[cfg(feature = "runs")]
pub use pages::{crosscheck_page, run_motions};
pub use scene::{
    ArmScene, InertiaBox, Motion, Pose, SceneBuilder, Solid, UrdfText, ViewJoint, ViewLink, motion,
    poses_at, reading_scene,
};

use thiserror::Error;

/// Why a page could not be built (nothing is written then).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ViewError {
    /// A number that would go into the page is NaN or infinite.
    #[error("{what} is {value}, not a finite number; no page is written")]
    NotFinite {
        /// Which number.
        what: String,
        /// Its value.
        value: f64,
    },
    /// The URDF could not be read.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// A joint vector of the wrong length.
    #[error(transparent)]
    WrongLength(#[from] crate::model::WrongLength),
    /// The scene could not be serialised.
    #[error("the page's scene: {0}")]
    Json(#[from] serde_json::Error),
}

/// `Ok(v)` when `v` is finite, else [`ViewError::NotFinite`] naming `what`.
pub fn finite(what: impl FnOnce() -> String, v: f64) -> Result<f64, ViewError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ViewError::NotFinite {
            what: what(),
            value: v,
        })
    }
}
