//! MuJoCo (feature `mujoco`): the C library of the `mujoco` Python wheel
//! (or of `MUJOCO_DIR`), as a [`Dynamics`] model ([`MujocoDynamics`], name
//! `mujoco`) and as a plant (`sim::MujocoPlant`, a `sim::Plant`).
//!
//! # What MuJoCo is given
//!
//! Every model and plant of an [`ArmModel`] compiles the MJCF that
//! [`model_mjcf`] writes from the model itself: one body per chain body with
//! its merged inertial, one hinge or slide joint per chain joint, no
//! geometry, and a `<compiler>` of [`MJCF_COMPILER`] and any `KEY=VALUE` of
//! [`MujocoOptions::compiler`] (`--mujoco-compiler`), which replaces a
//! default of the same key. MuJoCo therefore simulates the model, whatever
//! made it (a file, a string, an edit such as an audit family's scaled copy).
//!
//! Only `diff --engine mujoco` asks what MuJoCo's own URDF importer makes of
//! the file ([`MujocoArm::from_urdf`]); [`mujoco_urdf`] makes the copy it
//! compiles:
//! * every `<visual>` and `<collision>` is removed: contacts are off and the
//!   inertia is not taken from geometry, so geometry has no effect, and meshes
//!   (found or not) are never needed;
//! * moving joints off armcheck's chain become fixed joints at their lock
//!   value ([`ArmModel::locks`], 0 unless `--lock` says otherwise), as
//!   [`ArmModel`] treats them;
//! * a `<mujoco><compiler …/></mujoco>` block spells the settings out:
//!   `discardvisual="true" inertiafromgeom="false" balanceinertia="false"`,
//!   `fusestatic` left to MuJoCo (true for URDF) unless set, and the
//!   `--mujoco-compiler` settings.
//!
//! Joints are matched to the chain by name; the compiled model must have
//! exactly one degree of freedom per chain joint.
//!
//! # Fatal MuJoCo errors
//!
//! MuJoCo's default `mju_user_error` prints on stdout, waits for Enter and
//! exits the process. The shim installs its own: every shim call that runs
//! MuJoCo's engine (`mj_makeData`, `mj_forward`, `mj_step`, `mj_fullM`)
//! sets a `setjmp` point first, and the handler `longjmp`s back to it. The
//! jump crosses only C frames (MuJoCo's engine and the shim), never a Rust
//! frame, because MuJoCo calls no Rust code. The call then returns
//! [`MujocoError::Engine`] with MuJoCo's message, and the model is marked
//! failed: its data may be half updated, so every later call returns the
//! same error instead of running MuJoCo on it. Errors inside `mj_loadXML` are
//! caught by MuJoCo's compiler itself and come back as
//! [`MujocoError::Compile`]. Warnings go to stderr.
//!
//! # How MuJoCo's physics differs from armcheck's plants
//!
//! * M(q) is `mj_fullM`, which includes `dof_armature` on the diagonal (0 from
//!   URDF, which cannot state armature; a compiler setting could add it).
//! * `qfrc_bias` is C(q, q̇) q̇ + G(q); G is read at q̇ = 0 and b with gravity
//!   switched off.
//! * Damping `<dynamics damping>` is a passive force −d q̇, as in armcheck's
//!   plants, but MuJoCo's `euler` treats it implicitly (the step solves with
//!   M + h·D) and `implicitfast` is implicit in all velocity terms, where the
//!   analytic plant adds −d q̇ to the torque at each RK4 stage and Rapier
//!   integrates it inside its first-order step.
//! * `<dynamics friction>` becomes MuJoCo's `frictionloss`, a constraint
//!   force in the plant; armcheck's plants only report friction.
//! * The dynamics model switches constraints, springs and dampers off, so its
//!   forward dynamics is M⁻¹(τ − qfrc_bias) like every rigid-body model; the
//!   plant switches off contacts and joint limits (as the Rapier plant).

use std::ffi::{CStr, CString, c_char, c_int};
use std::ptr::NonNull;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use thiserror::Error;

use crate::dynamics::{Dynamics, DynamicsError};
use crate::model::{ArmModel, Inertial, JointKind, UrdfRobot, pose_to_isometry};

mod ffi {
    use std::ffi::{c_char, c_double, c_int};

    /// The shim's handle: one mjModel and its mjData.
    #[repr(C)]
    pub struct Sim {
        _private: [u8; 0],
    }

    unsafe extern "C" {
        pub fn ac_version() -> *const c_char;
        pub fn ac_header_version() -> c_int;
        pub fn ac_library_version() -> c_int;
        pub fn ac_load(
            name: *const c_char,
            text: *const c_char,
            len: c_int,
            err: *mut c_char,
            errsz: c_int,
        ) -> *mut Sim;
        pub fn ac_free(s: *mut Sim);
        pub fn ac_sizes(s: *const Sim, out: *mut c_int);
        pub fn ac_joint_id(s: *const Sim, name: *const c_char) -> c_int;
        pub fn ac_joint_name(s: *const Sim, j: c_int) -> *const c_char;
        pub fn ac_body_name(s: *const Sim, b: c_int) -> *const c_char;
        pub fn ac_joint_info(s: *const Sim, j: c_int, ints: *mut c_int, reals: *mut c_double);
        pub fn ac_body_info(s: *const Sim, b: c_int, reals: *mut c_double) -> c_int;
        pub fn ac_set_options(
            s: *mut Sim,
            timestep: c_double,
            integrator: c_int,
            gravity: *const c_double,
            disable: c_int,
        );
        pub fn ac_set_gravity(s: *mut Sim, gravity: *const c_double);
        pub fn ac_set_timestep(s: *mut Sim, timestep: c_double);
        pub fn ac_write(
            s: *mut Sim,
            qpos: *const c_double,
            qvel: *const c_double,
            applied: *const c_double,
        );
        pub fn ac_read(s: *const Sim, qpos: *mut c_double, qvel: *mut c_double);
        pub fn ac_forward(s: *mut Sim) -> c_int;
        pub fn ac_step(s: *mut Sim) -> c_int;
        pub fn ac_plant_step(
            s: *mut Sim,
            n: c_int,
            qposadr: *const c_int,
            dofadr: *const c_int,
            tau: *const c_double,
            q: *mut c_double,
            qd: *mut c_double,
        ) -> c_int;
        pub fn ac_full_m(s: *mut Sim, dst: *mut c_double) -> c_int;
        pub fn ac_error_message(s: *const Sim) -> *const c_char;
        pub fn ac_bias(s: *const Sim, dst: *mut c_double);
        pub fn ac_qacc(s: *const Sim, dst: *mut c_double);
        pub fn ac_warnings(s: *const Sim) -> c_int;
    }
}

// mjtDisableBit values (mjtype.h, stable since MuJoCo 2).
const DISABLE_CONSTRAINT: c_int = 1 << 0;
const DISABLE_LIMIT: c_int = 1 << 3;
const DISABLE_CONTACT: c_int = 1 << 4;
const DISABLE_SPRING: c_int = 1 << 5;
const DISABLE_DAMPER: c_int = 1 << 6;
// mjtJoint values.
const JOINT_SLIDE: c_int = 2;
const JOINT_HINGE: c_int = 3;

/// The name `--model` and `--plant` use.
pub const NAME: &str = "mujoco";

/// The compiler settings written unless [`MujocoOptions::compiler`] replaces them.
pub const DEFAULT_COMPILER: [(&str, &str); 3] = [
    ("discardvisual", "true"),
    ("inertiafromgeom", "false"),
    ("balanceinertia", "false"),
];

/// The MuJoCo library version, e.g. `3.3.0`.
pub fn version() -> String {
    // SAFETY: mj_versionString returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(ffi::ac_version()) }
        .to_string_lossy()
        .into_owned()
}

/// The loaded library's `mj_version()` against the `mjVERSION_HEADER` the
/// shim was compiled with: MuJoCo's structures change between versions, so a
/// model is compiled only when the two are equal.
fn check_library() -> Result<(), MujocoError> {
    // SAFETY: both return a plain int and touch no state.
    let (header, library) = unsafe { (ffi::ac_header_version(), ffi::ac_library_version()) };
    if header == library {
        return Ok(());
    }
    Err(MujocoError::Version {
        header: i64::from(header),
        library: i64::from(library),
        built_with: env!("ARMCHECK_MUJOCO_LIBRARY"),
    })
}

/// Why MuJoCo could not read or run the arm.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MujocoError {
    /// The MuJoCo library loaded at run time is not the version whose
    /// headers armcheck was built with.
    #[error(
        "the MuJoCo library loaded has mj_version() = {library}, but armcheck was built \
         with headers of mjVERSION_HEADER = {header} (library {built_with}); rebuild \
         armcheck against the library it runs with (set MUJOCO_DIR, or install the \
         matching `mujoco` wheel for python3), or run it with the library it was built with"
    )]
    Version {
        /// `mjVERSION_HEADER` of the headers compiled in.
        header: i64,
        /// `mj_version()` of the library loaded.
        library: i64,
        /// The library file the build found.
        built_with: &'static str,
    },
    /// urdf-rs could not re-read or rewrite the URDF for MuJoCo.
    #[error("{file}: cannot prepare the URDF for MuJoCo: {message}")]
    Urdf {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// MuJoCo stopped with a fatal error (`mju_error`, e.g. its arena
    /// memory exhausted) in a call on this model.
    #[error("{file}: MuJoCo stopped with an error: {message}")]
    Engine {
        /// The file.
        file: String,
        /// MuJoCo's message.
        message: String,
    },
    /// MuJoCo's compiler refused the document.
    #[error("{file}: MuJoCo's compiler refused it: {message}")]
    Compile {
        /// The file.
        file: String,
        /// MuJoCo's message.
        message: String,
    },
    /// A `--mujoco-compiler` setting that cannot be written as an XML attribute.
    #[error("--mujoco-compiler {key}={value}: {reason}")]
    BadSetting {
        /// The attribute.
        key: String,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A chain joint MuJoCo's model does not have, or has as another kind.
    #[error("{file}: joint '{joint}': {reason}")]
    Joint {
        /// The file.
        file: String,
        /// The URDF joint.
        joint: String,
        /// What is wrong with MuJoCo's version of it.
        reason: String,
    },
    /// MuJoCo's model has degrees of freedom off armcheck's chain.
    #[error("{file}: MuJoCo's model has {nv} degrees of freedom (nq = {nq}), the chain {dof}")]
    ExtraDofs {
        /// The file.
        file: String,
        /// MuJoCo's nq.
        nq: usize,
        /// MuJoCo's nv.
        nv: usize,
        /// The chain's moving joints.
        dof: usize,
    },
    /// A state, torque or setting value that is not finite or out of range.
    #[error("{what} = {value} is not usable")]
    BadValue {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A vector of the wrong length.
    #[error(transparent)]
    WrongLength(#[from] crate::model::WrongLength),
}

/// MuJoCo's time integrator (`mjtIntegrator`), `--mujoco-integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MujocoIntegrator {
    /// Semi-implicit Euler, damping implicit (`mjINT_EULER`): first order.
    Euler,
    /// Classic 4th-order Runge–Kutta (`mjINT_RK4`): the analytic plant's scheme.
    Rk4,
    /// Implicit in velocity without the RNE derivative (`mjINT_IMPLICITFAST`): first order.
    ImplicitFast,
}

impl MujocoIntegrator {
    /// Every integrator with its command-line name.
    pub const ALL: [(&'static str, MujocoIntegrator); 3] = [
        ("euler", MujocoIntegrator::Euler),
        ("rk4", MujocoIntegrator::Rk4),
        ("implicitfast", MujocoIntegrator::ImplicitFast),
    ];

    /// Parses `euler`, `rk4` or `implicitfast`.
    pub fn parse(word: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == word).map(|(_, i)| *i)
    }

    /// The command-line name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, i)| *i == self)
            .map_or("euler", |(n, _)| n)
    }

    fn code(self) -> c_int {
        match self {
            MujocoIntegrator::Euler => 0,
            MujocoIntegrator::Rk4 => 1,
            MujocoIntegrator::ImplicitFast => 3,
        }
    }

    /// Order at which this integrator's closed loop approaches the analytic
    /// plant (RK4) as dt halves; `None` for RK4, the same scheme as the
    /// analytic plant, whose gap stays at rounding level instead.
    pub fn expected_order(self) -> Option<f64> {
        match self {
            MujocoIntegrator::Rk4 => None,
            _ => Some(1.0),
        }
    }
}

/// How MuJoCo reads and steps the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct MujocoOptions {
    /// Extra or replacing `<compiler>` attributes (`--mujoco-compiler KEY=VALUE`).
    pub compiler: Vec<(String, String)>,
    /// The plant's integrator.
    pub integrator: MujocoIntegrator,
    /// Keep the joints' friction (`<dynamics friction>`) as MuJoCo's `frictionloss`
    /// (true by default, as MuJoCo reads the file); false compiles the arm
    /// without it, the Coulomb-free physics of armcheck's own plants.
    pub friction: bool,
}

impl Default for MujocoOptions {
    fn default() -> Self {
        MujocoOptions {
            compiler: Vec::new(),
            integrator: MujocoIntegrator::Euler,
            friction: true,
        }
    }
}

/// Checks that a setting can be written as `key="value"`.
fn check_setting(key: &str, value: &str) -> Result<(), MujocoError> {
    let bad = |reason| MujocoError::BadSetting {
        key: key.to_string(),
        value: value.to_string(),
        reason,
    };
    if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(bad("the key must be letters, digits or '_'"));
    }
    if value.chars().any(|c| matches!(c, '"' | '<' | '>' | '&')) {
        return Err(bad("the value may not contain \" < > or &"));
    }
    Ok(())
}

/// The `<compiler …/>` element: `defaults`, then the user's settings replacing them.
fn compiler_element(
    defaults: &[(&str, &str)],
    settings: &[(String, String)],
) -> Result<String, MujocoError> {
    let mut all: Vec<(String, String)> = defaults
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    for (k, v) in settings {
        check_setting(k, v)?;
        match all.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.clone(),
            None => all.push((k.clone(), v.clone())),
        }
    }
    let attrs: Vec<String> = all.iter().map(|(k, v)| format!("{k}=\"{v}\"")).collect();
    Ok(format!("<compiler {}/>", attrs.join(" ")))
}

/// The copy of a URDF (read once, [`UrdfRobot`]) that MuJoCo's importer
/// compiles (see the module documentation):
/// geometry removed, moving joints off `chain` fixed at their value in
/// `locks` (0 when absent), and the `<mujoco><compiler/></mujoco>` block with
/// the `compiler` settings.
pub fn mujoco_urdf(
    urdf: &UrdfRobot,
    chain: &[String],
    locks: &[(String, f64)],
    compiler: &[(String, String)],
) -> Result<String, MujocoError> {
    let source = urdf.source();
    let fail = |message: String| MujocoError::Urdf {
        file: source.to_string(),
        message,
    };
    let mut robot = urdf.robot().clone();
    for link in &mut robot.links {
        link.visual.clear();
        link.collision.clear();
    }
    for joint in &mut robot.joints {
        let moving = matches!(
            joint.joint_type,
            urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic
        );
        if !moving || chain.contains(&joint.name) {
            continue;
        }
        let q = locks
            .iter()
            .find(|(n, _)| *n == joint.name)
            .map_or(0.0, |(_, v)| *v);
        let axis = Vector3::from(*joint.axis.xyz);
        let motion = match joint.joint_type {
            urdf_rs::JointType::Prismatic => {
                Isometry3::translation(q * axis.x, q * axis.y, q * axis.z)
            }
            _ => Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_scaled_axis(axis.normalize() * q),
            ),
        };
        let pose = pose_to_isometry(&joint.origin) * motion;
        let (r, p, y) = pose.rotation.euler_angles();
        joint.origin.xyz = urdf_rs::Vec3(pose.translation.vector.into());
        joint.origin.rpy = urdf_rs::Vec3([r, p, y]);
        joint.joint_type = urdf_rs::JointType::Fixed;
    }
    let written = urdf_rs::write_to_string(&robot).map_err(|e| fail(e.to_string()))?;
    let open = written
        .find("<robot")
        .and_then(|at| written[at..].find('>').map(|end| at + end + 1))
        .ok_or_else(|| fail("urdf-rs wrote no <robot> element".into()))?;
    let block = format!(
        "<mujoco>{}</mujoco>",
        compiler_element(&DEFAULT_COMPILER, compiler)?
    );
    Ok(format!("{}{block}{}", &written[..open], &written[open..]))
}

/// The compiler settings of the MJCF made from a model ([`model_mjcf`]),
/// unless [`MujocoOptions::compiler`] replaces them: radians (MJCF's default
/// is degrees), and the inertials as written.
pub const MJCF_COMPILER: [(&str, &str); 3] = [
    ("angle", "radian"),
    ("inertiafromgeom", "false"),
    ("balanceinertia", "false"),
];

/// `text` with the five XML special characters escaped, for an attribute.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `<inertial>` of a body: centre of mass, mass and the tensor about the
/// centre of mass in body axes (`fullinertia`, which MuJoCo diagonalises).
fn inertial_element(inertial: &Inertial) -> String {
    let (c, t) = (inertial.com, inertial.inertia);
    format!(
        "<inertial pos=\"{} {} {}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        c.x,
        c.y,
        c.z,
        inertial.mass,
        t[(0, 0)],
        t[(1, 1)],
        t[(2, 2)],
        t[(0, 1)],
        t[(0, 2)],
        t[(1, 2)]
    )
}

/// The MJCF document of `model` itself, which MuJoCo compiles for every
/// model and plant of an [`ArmModel`]: one body per chain body, nested in
/// chain order, each at its joint's origin in the previous body's frame
/// (`pos`, `quat`: f64 values written exactly), with a hinge or slide joint
/// at the body origin along the joint's axis, the joint's damping, friction
/// (`frictionloss`) and, when both are finite, its position limits
/// (`range`), and the merged inertial. The base is a body without a joint.
/// No geometry is written: contacts and geometry-derived inertia have
/// nothing to act on. `compiler` settings replace or extend
/// [`MJCF_COMPILER`]; without `friction` every `frictionloss` is 0. Any edit of the model ([`ArmModel::edit`]) is therefore
/// what MuJoCo simulates.
pub fn model_mjcf(
    model: &ArmModel,
    compiler: &[(String, String)],
    friction: bool,
) -> Result<String, MujocoError> {
    use std::fmt::Write;
    let mut out = format!(
        "<mujoco model=\"{}\">{}<worldbody>",
        escape(model.name()),
        compiler_element(&MJCF_COMPILER, compiler)?
    );
    let bodies = model.bodies();
    let base = &bodies[0];
    // MuJoCo names its world body "world": a base link of that name (the
    // xArm7's) gets a suffix no other body has.
    let mut base_name = base.name.clone();
    while base_name == "world" || bodies[1..].iter().any(|b| b.name == base_name) {
        base_name.push('_');
    }
    // Writing to a String cannot fail.
    let _ = write!(out, "<body name=\"{}\">", escape(&base_name));
    if base.inertial.mass > 0.0 {
        out.push_str(&inertial_element(&base.inertial));
    }
    for (joint, body) in model.joints().iter().zip(&bodies[1..]) {
        let (p, r) = (joint.origin.translation.vector, joint.origin.rotation);
        let a = joint.axis.as_ref();
        let _ = write!(
            out,
            "<body name=\"{}\" pos=\"{} {} {}\" quat=\"{} {} {} {}\">",
            escape(&body.name),
            p.x,
            p.y,
            p.z,
            r.w,
            r.i,
            r.j,
            r.k
        );
        let kind = if joint.kind.is_rotational() {
            "hinge"
        } else {
            "slide"
        };
        let _ = write!(
            out,
            "<joint name=\"{}\" type=\"{kind}\" axis=\"{} {} {}\" damping=\"{}\" frictionloss=\"{}\"",
            escape(&joint.name),
            a.x,
            a.y,
            a.z,
            joint.damping,
            if friction { joint.friction } else { 0.0 }
        );
        let l = &joint.limits;
        if l.lower.is_finite() && l.upper.is_finite() {
            let _ = write!(out, " limited=\"true\" range=\"{} {}\"", l.lower, l.upper);
        }
        out.push_str("/>");
        out.push_str(&inertial_element(&body.inertial));
    }
    for _ in 0..bodies.len() {
        out.push_str("</body>");
    }
    out.push_str("</worldbody></mujoco>");
    Ok(out)
}

/// A compiled MuJoCo model and its data, with the chain's joints located.
pub struct MujocoArm {
    sim: NonNull<ffi::Sim>,
    file: String,
    nv: usize,
    /// MuJoCo joint id of each chain joint.
    joint_ids: Vec<c_int>,
    /// qpos address of each chain joint.
    qpos_of: Vec<usize>,
    /// dof address of each chain joint.
    dof_of: Vec<usize>,
    /// `qpos_of` and `dof_of` as C ints, for the shim's plant step.
    qpos_adr: Vec<c_int>,
    dof_adr: Vec<c_int>,
    gravity: [f64; 3],
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    applied: Vec<f64>,
    full_m: Vec<f64>,
    out: Vec<f64>,
}

// SAFETY: the handle is owned exclusively by this value; MuJoCo's model and
// data are plain heap memory with no thread affinity.
unsafe impl Send for MujocoArm {}

impl Drop for MujocoArm {
    fn drop(&mut self) {
        // SAFETY: the handle came from ac_load and is freed once.
        unsafe { ffi::ac_free(self.sim.as_ptr()) }
    }
}

/// One MuJoCo joint as compiled.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MujocoJoint {
    /// The joint name.
    pub name: String,
    /// `hinge`, `slide`, `ball` or `free`.
    pub kind: &'static str,
    /// The body the joint moves.
    pub body: String,
    /// Axis in that body's frame.
    pub axis: [f64; 3],
    /// Range (lower, upper) when limited.
    pub range: Option<[f64; 2]>,
    /// Viscous damping.
    pub damping: f64,
    /// Armature (added to M's diagonal).
    pub armature: f64,
    /// Friction loss.
    pub frictionloss: f64,
}

/// One MuJoCo body at the current state (after a forward pass).
#[derive(Debug, Clone, PartialEq)]
pub struct MujocoBody {
    /// The body name (the URDF link that defines it).
    pub name: String,
    /// The parent body (None for MuJoCo's world body).
    pub parent: Option<String>,
    /// Body frame in the world.
    pub pose: Isometry3<f64>,
    /// Mass.
    pub mass: f64,
    /// Centre of mass in the world.
    pub com: Point3<f64>,
    /// Rotational inertia about the centre of mass, world axes.
    pub inertia: Matrix3<f64>,
}

fn name_at(ptr: *const c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        // SAFETY: MuJoCo's names are NUL-terminated strings inside the model.
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    }
}

impl MujocoArm {
    /// Compiles `model` itself with MuJoCo: the MJCF of [`model_mjcf`]
    /// (with [`MujocoOptions::compiler`]), through MuJoCo's virtual file
    /// system, and locates the chain's joints by name. Every model and plant
    /// of an arm is built so: what MuJoCo simulates is the model, edits
    /// included.
    pub fn new(model: &ArmModel, options: &MujocoOptions) -> Result<Self, MujocoError> {
        let document = model_mjcf(model, &options.compiler, options.friction)?;
        Self::chain_of(&document, "armcheck.xml", model)
    }

    /// Compiles the URDF `urdf` that `model` was read from with MuJoCo's
    /// own URDF importer ([`mujoco_urdf`]'s copy: geometry removed, the
    /// off-chain joints fixed at [`ArmModel::locks`], the compiler block),
    /// and locates the chain's joints by name: the question of `diff
    /// --engine mujoco`, what MuJoCo makes of the file.
    pub fn from_urdf(
        urdf: &UrdfRobot,
        model: &ArmModel,
        options: &MujocoOptions,
    ) -> Result<Self, MujocoError> {
        let chain: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
        let document = mujoco_urdf(urdf, &chain, model.locks(), &options.compiler)?;
        Self::chain_of(&document, "armcheck.urdf", model)
    }

    /// Compiles `document` (named `name`) and locates `model`'s chain in it.
    fn chain_of(document: &str, name: &str, model: &ArmModel) -> Result<Self, MujocoError> {
        let mut arm = Self::compile(document, model.source(), name)?;
        arm.locate(model.joints().iter().map(|j| (j.name.as_str(), j.kind)))?;
        arm.set_arm_gravity(model)?;
        Ok(arm)
    }

    /// Compiles an MJCF document as it is (its own `<compiler>`), locates the
    /// joints named `joints` (each of the kind `model`'s chain joint of the
    /// same place has; `joints[i]` is the name of `model.joints[i]` in the
    /// MJCF), and takes gravity from `model` (the MJCF's `<option gravity>`
    /// is replaced, so that G compares the bodies, not the settings).
    pub fn from_mjcf(
        text: &str,
        file: &str,
        model: &ArmModel,
        joints: &[String],
    ) -> Result<Self, MujocoError> {
        let mut arm = Self::compile(text, file, "armcheck.xml")?;
        arm.locate(
            joints
                .iter()
                .zip(model.joints())
                .map(|(name, j)| (name.as_str(), j.kind)),
        )?;
        arm.set_arm_gravity(model)?;
        Ok(arm)
    }

    /// Takes `model`'s gravity (checked finite).
    fn set_arm_gravity(&mut self, model: &ArmModel) -> Result<(), MujocoError> {
        let g = model.gravity();
        for (what, value) in [("gravity x", g.x), ("gravity y", g.y), ("gravity z", g.z)] {
            if !value.is_finite() {
                return Err(MujocoError::BadValue { what, value });
            }
        }
        self.gravity = [g.x, g.y, g.z];
        Ok(())
    }

    /// Compiles a document (URDF or MJCF, by `name`'s extension) as is.
    pub fn compile(document: &str, file: &str, name: &str) -> Result<Self, MujocoError> {
        check_library()?;
        let compile = |message: String| MujocoError::Compile {
            file: file.to_string(),
            message,
        };
        let len = c_int::try_from(document.len())
            .map_err(|_| compile("the document is too long".into()))?;
        let cname = CString::new(name).map_err(|_| compile("a NUL in the name".into()))?;
        let mut err = vec![0 as c_char; 1000];
        // One compilation at a time: the batch loops build models on several
        // threads, and MuJoCo's documentation does not promise that its XML
        // compiler is reentrant (stepping separate models is).
        static COMPILER: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let _one = COMPILER
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        // SAFETY: the text pointer and length describe `document`; err is writable.
        let raw = unsafe {
            ffi::ac_load(
                cname.as_ptr(),
                document.as_ptr().cast(),
                len,
                err.as_mut_ptr(),
                err.len() as c_int,
            )
        };
        let Some(sim) = NonNull::new(raw) else {
            return Err(compile(name_at(err.as_ptr())));
        };
        let mut sizes = [0 as c_int; 4];
        // SAFETY: a live handle; sizes has the four slots the shim writes.
        unsafe { ffi::ac_sizes(sim.as_ptr(), sizes.as_mut_ptr()) };
        let [nq, nv] = [sizes[0], sizes[1]].map(|n| usize::try_from(n).unwrap_or(0));
        Ok(MujocoArm {
            sim,
            file: file.to_string(),
            nv,
            joint_ids: Vec::new(),
            qpos_of: Vec::new(),
            dof_of: Vec::new(),
            qpos_adr: Vec::new(),
            dof_adr: Vec::new(),
            gravity: [0.0, 0.0, -9.81],
            qpos: vec![0.0; nq],
            qvel: vec![0.0; nv],
            applied: vec![0.0; nv],
            full_m: vec![0.0; nv * nv],
            out: vec![0.0; nv],
        })
    }

    fn sizes(&self) -> [usize; 4] {
        let mut sizes = [0 as c_int; 4];
        // SAFETY: a live handle; four slots.
        unsafe { ffi::ac_sizes(self.sim.as_ptr(), sizes.as_mut_ptr()) };
        sizes.map(|n| usize::try_from(n).unwrap_or(0))
    }

    /// Finds each chain joint (name, kind) in MuJoCo's model, which must
    /// have no other degree of freedom.
    fn locate<'a>(
        &mut self,
        joints: impl ExactSizeIterator<Item = (&'a str, JointKind)>,
    ) -> Result<(), MujocoError> {
        let [nq, nv, _, _] = self.sizes();
        let dof = joints.len();
        if nq != dof || nv != dof {
            return Err(MujocoError::ExtraDofs {
                file: self.file.clone(),
                nq,
                nv,
                dof,
            });
        }
        for (name, kind) in joints {
            let fail = |reason: String| MujocoError::Joint {
                file: self.file.clone(),
                joint: name.to_string(),
                reason,
            };
            let cname = CString::new(name).map_err(|_| fail("a NUL in the name".into()))?;
            // SAFETY: a live handle and a NUL-terminated name.
            let id = unsafe { ffi::ac_joint_id(self.sim.as_ptr(), cname.as_ptr()) };
            if id < 0 {
                return Err(fail("MuJoCo's model has no joint of this name".into()));
            }
            let (ints, _) = self.joint_raw(id);
            let want = if kind == JointKind::Prismatic {
                JOINT_SLIDE
            } else {
                JOINT_HINGE
            };
            if ints[0] != want {
                return Err(fail(format!("MuJoCo made it a joint of type {}", ints[0])));
            }
            // MuJoCo's own addresses; checked in range because the shim's
            // plant step indexes qpos and qvel with them unchecked.
            let [qpos_adr, dof_adr] = [ints[1], ints[2]];
            let at = |adr: c_int, len: usize| usize::try_from(adr).ok().filter(|&a| a < len);
            let (Some(qpos_at), Some(dof_at)) = (at(qpos_adr, nq), at(dof_adr, nv)) else {
                return Err(fail(format!(
                    "MuJoCo gave it qpos address {qpos_adr} and dof address {dof_adr}, \
                     outside nq = {nq} and nv = {nv}"
                )));
            };
            self.joint_ids.push(id);
            self.qpos_of.push(qpos_at);
            self.dof_of.push(dof_at);
            self.qpos_adr.push(qpos_adr);
            self.dof_adr.push(dof_adr);
        }
        Ok(())
    }

    fn joint_raw(&self, id: c_int) -> ([c_int; 5], [f64; 8]) {
        let mut ints = [0 as c_int; 5];
        let mut reals = [0.0; 8];
        // SAFETY: id is a valid joint id; the arrays have the sizes the shim writes.
        unsafe { ffi::ac_joint_info(self.sim.as_ptr(), id, ints.as_mut_ptr(), reals.as_mut_ptr()) };
        (ints, reals)
    }

    /// Number of chain joints.
    pub fn dof(&self) -> usize {
        self.dof_of.len()
    }

    /// The file MuJoCo read.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Sets MuJoCo's timestep, integrator and gravity, and switches features
    /// off (`mjtDisableBit` flags).
    fn configure(&mut self, timestep: f64, integrator: MujocoIntegrator, disable: c_int) {
        // SAFETY: a live handle; gravity has three entries.
        unsafe {
            ffi::ac_set_options(
                self.sim.as_ptr(),
                timestep,
                integrator.code(),
                self.gravity.as_ptr(),
                disable,
            )
        }
    }

    fn set_gravity(&mut self, on: bool) {
        let g = if on { self.gravity } else { [0.0; 3] };
        // SAFETY: a live handle; three entries.
        unsafe { ffi::ac_set_gravity(self.sim.as_ptr(), g.as_ptr()) }
    }

    /// Checks that `v` has one finite value per chain joint.
    fn check(&self, what: &'static str, v: &[f64]) -> Result<(), MujocoError> {
        crate::model::check_len(what, v.len(), self.dof())?;
        match v.iter().find(|x| !x.is_finite()) {
            Some(&value) => Err(MujocoError::BadValue { what, value }),
            None => Ok(()),
        }
    }

    /// Writes (q, q̇, τ) in chain order into MuJoCo's qpos, qvel, qfrc_applied.
    fn write(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<(), MujocoError> {
        let n = self.dof();
        for (what, v) in [("q", q), ("q̇", qd), ("τ", tau)] {
            self.check(what, v)?;
        }
        for i in 0..n {
            self.qpos[self.qpos_of[i]] = q[i];
            self.qvel[self.dof_of[i]] = qd[i];
            self.applied[self.dof_of[i]] = tau[i];
        }
        // SAFETY: a live handle; the buffers have nq, nv and nv entries.
        unsafe {
            ffi::ac_write(
                self.sim.as_ptr(),
                self.qpos.as_ptr(),
                self.qvel.as_ptr(),
                self.applied.as_ptr(),
            )
        }
        Ok(())
    }

    /// Reads MuJoCo's qpos and qvel back in chain order.
    fn read(&mut self, q: &mut DVector<f64>, qd: &mut DVector<f64>) {
        // SAFETY: a live handle; buffers of nq and nv entries.
        unsafe {
            ffi::ac_read(
                self.sim.as_ptr(),
                self.qpos.as_mut_ptr(),
                self.qvel.as_mut_ptr(),
            )
        }
        for (q, &at) in q.as_mut_slice().iter_mut().zip(&self.qpos_of) {
            *q = self.qpos[at];
        }
        for (qd, &at) in qd.as_mut_slice().iter_mut().zip(&self.dof_of) {
            *qd = self.qvel[at];
        }
    }

    /// A guarded shim call's status: a fatal MuJoCo error (`mju_error`)
    /// becomes [`MujocoError::Engine`]; the model is then unusable and
    /// every later call returns the same error.
    fn status(&self, code: c_int) -> Result<(), MujocoError> {
        if code == 0 {
            return Ok(());
        }
        Err(MujocoError::Engine {
            file: self.file.clone(),
            // SAFETY: a live handle; the message is a NUL-terminated buffer in it.
            message: name_at(unsafe { ffi::ac_error_message(self.sim.as_ptr()) }),
        })
    }

    fn forward(&mut self) -> Result<(), MujocoError> {
        // SAFETY: a live handle.
        let code = unsafe { ffi::ac_forward(self.sim.as_ptr()) };
        self.status(code)
    }

    /// After a forward pass: MuJoCo's dense M (nv × nv) into `full_m`.
    fn full_mass_matrix(&mut self) -> Result<(), MujocoError> {
        // SAFETY: a live handle; full_m has nv² entries.
        let code = unsafe { ffi::ac_full_m(self.sim.as_ptr(), self.full_m.as_mut_ptr()) };
        self.status(code)
    }

    /// After a forward pass: M(q) of the chain (armature included).
    fn read_mass_matrix(&mut self, m: &mut DMatrix<f64>) -> Result<(), MujocoError> {
        self.full_mass_matrix()?;
        for (i, &di) in self.dof_of.iter().enumerate() {
            for (j, &dj) in self.dof_of.iter().enumerate() {
                m[(i, j)] = self.full_m[di * self.nv + dj];
            }
        }
        Ok(())
    }

    /// After a forward pass: `out += M(q) v` over the chain.
    fn add_mass_times(&mut self, v: &[f64], out: &mut DVector<f64>) -> Result<(), MujocoError> {
        self.full_mass_matrix()?;
        for (i, &di) in self.dof_of.iter().enumerate() {
            for (j, &dj) in self.dof_of.iter().enumerate() {
                out[i] += self.full_m[di * self.nv + dj] * v[j];
            }
        }
        Ok(())
    }

    /// After a forward pass: `qfrc_bias` (or `qacc` when `acc`) of the chain.
    fn read_vector(&mut self, acc: bool, v: &mut DVector<f64>) {
        // SAFETY: a live handle; out has nv entries.
        unsafe {
            if acc {
                ffi::ac_qacc(self.sim.as_ptr(), self.out.as_mut_ptr())
            } else {
                ffi::ac_bias(self.sim.as_ptr(), self.out.as_mut_ptr())
            }
        }
        for (i, &d) in self.dof_of.iter().enumerate() {
            v[i] = self.out[d];
        }
    }

    /// The compiled joints, in MuJoCo's order.
    pub fn joints(&self) -> Vec<MujocoJoint> {
        let njnt = self.sizes()[3];
        (0..njnt)
            .filter_map(|j| c_int::try_from(j).ok())
            .map(|j| {
                let (ints, r) = self.joint_raw(j);
                MujocoJoint {
                    // SAFETY: valid ids of a live model.
                    name: name_at(unsafe { ffi::ac_joint_name(self.sim.as_ptr(), j) }),
                    kind: match ints[0] {
                        0 => "free",
                        1 => "ball",
                        JOINT_SLIDE => "slide",
                        _ => "hinge",
                    },
                    body: name_at(unsafe { ffi::ac_body_name(self.sim.as_ptr(), ints[3]) }),
                    axis: [r[0], r[1], r[2]],
                    range: (ints[4] != 0).then_some([r[3], r[4]]),
                    damping: r[5],
                    armature: r[6],
                    frictionloss: r[7],
                }
            })
            .collect()
    }

    /// Every body (MuJoCo's world body first) at chain position `q`.
    pub fn bodies_at(&mut self, q: &[f64]) -> Result<Vec<MujocoBody>, MujocoError> {
        let zeros = vec![0.0; self.dof()];
        self.write(q, &zeros, &zeros)?;
        self.forward()?;
        let nbody = self.sizes()[2];
        let mut bodies = Vec::with_capacity(nbody);
        for b in (0..nbody).filter_map(|b| c_int::try_from(b).ok()) {
            let mut r = [0.0; 23];
            // SAFETY: a valid body id; 23 slots.
            let parent = unsafe { ffi::ac_body_info(self.sim.as_ptr(), b, r.as_mut_ptr()) };
            let rotation =
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r[4], r[5], r[6], r[7]));
            let frame = Matrix3::from_row_slice(&r[11..20]);
            let inertia = frame
                * Matrix3::from_diagonal(&Vector3::new(r[20], r[21], r[22]))
                * frame.transpose();
            bodies.push(MujocoBody {
                // SAFETY: valid ids of a live model.
                name: name_at(unsafe { ffi::ac_body_name(self.sim.as_ptr(), b) }),
                parent: (b > 0)
                    .then(|| name_at(unsafe { ffi::ac_body_name(self.sim.as_ptr(), parent) })),
                pose: Isometry3::from_parts(Vector3::new(r[1], r[2], r[3]).into(), rotation),
                mass: r[0],
                com: Point3::new(r[8], r[9], r[10]),
                inertia,
            });
        }
        Ok(bodies)
    }

    /// Prepares the arm to be stepped as a plant with `integrator`: contacts
    /// and joint limits off, gravity on, at rest at q = 0, timestep `dt`.
    pub fn prepare_plant(
        &mut self,
        dt: f64,
        integrator: MujocoIntegrator,
    ) -> Result<(), MujocoError> {
        self.configure(dt, integrator, DISABLE_CONTACT | DISABLE_LIMIT);
        let zeros = vec![0.0; self.dof()];
        self.write(&zeros, &zeros, &zeros)
    }

    /// Sets the timestep of [`MujocoArm::step`] (s).
    pub fn set_timestep(&mut self, dt: f64) {
        // SAFETY: a live handle.
        unsafe { ffi::ac_set_timestep(self.sim.as_ptr(), dt) };
    }

    /// Writes (q, q̇, τ) in chain order into qpos, qvel and qfrc_applied.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<(), MujocoError> {
        self.write(q, qd, tau)
    }

    /// The plant's step: τ (chain order, checked finite) into
    /// `qfrc_applied`, one `mj_step` from the (q, q̇) MuJoCo holds (as
    /// [`MujocoArm::set_state`] or the last step left them), then (q, q̇) read
    /// back in chain order; all in one shim call, under the error guard.
    ///
    /// `Ok(true)` when every value read back is finite and MuJoCo has raised
    /// no warning ([`MujocoArm::warnings`]), `Ok(false)` when not: the caller
    /// then looks for which.
    pub fn step_with_torque(
        &mut self,
        tau: &[f64],
        q: &mut DVector<f64>,
        qd: &mut DVector<f64>,
    ) -> Result<bool, MujocoError> {
        self.check("τ", tau)?;
        crate::model::check_len("q", q.len(), self.dof())?;
        crate::model::check_len("q̇", qd.len(), self.dof())?;
        let n = c_int::try_from(self.dof()).unwrap_or(0);
        // SAFETY: a live handle; tau, q, qd and both address lists have dof
        // entries, and the addresses are within qpos and qvel (`locate`).
        let code = unsafe {
            ffi::ac_plant_step(
                self.sim.as_ptr(),
                n,
                self.qpos_adr.as_ptr(),
                self.dof_adr.as_ptr(),
                tau.as_ptr(),
                q.as_mut_ptr(),
                qd.as_mut_ptr(),
            )
        };
        match code {
            2 => Ok(false),
            code => self.status(code).map(|()| true),
        }
    }

    /// One `mj_step`, then (q, q̇) read back in chain order (each of one
    /// value per chain joint).
    pub fn step(&mut self, q: &mut DVector<f64>, qd: &mut DVector<f64>) -> Result<(), MujocoError> {
        crate::model::check_len("q", q.len(), self.dof())?;
        crate::model::check_len("q̇", qd.len(), self.dof())?;
        // SAFETY: a live handle.
        let code = unsafe { ffi::ac_step(self.sim.as_ptr()) };
        self.status(code)?;
        self.read(q, qd);
        Ok(())
    }

    /// The engine benchmark's reference step (`benches/engine.rs`), against
    /// which the wrapper's overhead is measured; not a plant step.
    ///
    /// One `mj_step` on this model's data under the same error guard as
    /// every other call, as a direct MuJoCo user calls it otherwise: the
    /// state and torque stay what MuJoCo holds (set them with
    /// [`MujocoArm::set_state`]), nothing is read back or checked for
    /// finiteness. A fatal MuJoCo error returns [`MujocoError::Engine`], and
    /// a model that already failed is not stepped. Use [`MujocoArm::step`]
    /// or `sim::MujocoPlant` to simulate.
    pub fn bench_raw_step(&mut self) -> Result<(), MujocoError> {
        // SAFETY: a live handle.
        let code = unsafe { ffi::ac_step(self.sim.as_ptr()) };
        self.status(code)
    }

    /// Warnings MuJoCo raised so far (instabilities, bad values).
    pub fn warnings(&self) -> usize {
        // SAFETY: a live handle.
        usize::try_from(unsafe { ffi::ac_warnings(self.sim.as_ptr()) }).unwrap_or(0)
    }
}

/// A MuJoCo error as a dynamics error of the `mujoco` model.
pub fn engine(e: MujocoError) -> DynamicsError {
    DynamicsError::Engine {
        model: NAME,
        reason: e.to_string(),
    }
}

/// MuJoCo's rigid-body terms of the arm (model name `mujoco`): M from
/// `mj_fullM`, b and G from `qfrc_bias`, q̈ from `qacc` with constraints,
/// springs and dampers off.
pub struct MujocoDynamics {
    arm: MujocoArm,
    zeros: Vec<f64>,
}

impl MujocoDynamics {
    /// Compiles the arm ([`MujocoArm::new`]) for rigid-body queries.
    pub fn new(model: &ArmModel, options: &MujocoOptions) -> Result<Self, MujocoError> {
        Ok(Self::from_arm(MujocoArm::new(model, options)?))
    }

    /// Rigid-body queries of a compiled model (e.g. [`MujocoArm::from_mjcf`]).
    pub fn from_arm(mut arm: MujocoArm) -> Self {
        let disable =
            DISABLE_CONSTRAINT | DISABLE_CONTACT | DISABLE_LIMIT | DISABLE_SPRING | DISABLE_DAMPER;
        arm.configure(1e-3, MujocoIntegrator::Euler, disable);
        let zeros = vec![0.0; arm.dof()];
        MujocoDynamics { arm, zeros }
    }

    /// The compiled model.
    pub fn arm(&mut self) -> &mut MujocoArm {
        &mut self.arm
    }

    /// Forward pass at (q, q̇, τ) with gravity on or off.
    fn at(
        &mut self,
        q: &[f64],
        qd: Option<&[f64]>,
        tau: Option<&[f64]>,
        gravity: bool,
    ) -> Result<(), MujocoError> {
        let zeros = std::mem::take(&mut self.zeros);
        let result = self
            .arm
            .write(q, qd.unwrap_or(&zeros), tau.unwrap_or(&zeros));
        self.zeros = zeros;
        result?;
        self.arm.set_gravity(gravity);
        self.arm.forward()
    }

    /// M(q) (armature included) into `m`.
    pub fn mass_matrix_into(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MujocoError> {
        self.at(q, None, None, false)?;
        self.arm.read_mass_matrix(m)
    }

    /// b = C(q, q̇) q̇: `qfrc_bias` with gravity off.
    pub fn bias_into(
        &mut self,
        q: &[f64],
        qd: &[f64],
        b: &mut DVector<f64>,
    ) -> Result<(), MujocoError> {
        self.at(q, Some(qd), None, false)?;
        self.arm.read_vector(false, b);
        Ok(())
    }

    /// G(q): `qfrc_bias` at q̇ = 0.
    pub fn gravity_into(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MujocoError> {
        self.at(q, None, None, true)?;
        self.arm.read_vector(false, g);
        Ok(())
    }

    /// q̈ = M⁻¹(τ − qfrc_bias): MuJoCo's `qacc` with nothing but rigid-body terms.
    pub fn acceleration_into(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut DVector<f64>,
    ) -> Result<(), MujocoError> {
        self.at(q, Some(qd), Some(tau), true)?;
        self.arm.read_vector(true, qdd);
        Ok(())
    }

    /// τ = M q̈ + qfrc_bias.
    pub fn torque_into(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut DVector<f64>,
    ) -> Result<(), MujocoError> {
        self.at(q, Some(qd), None, true)?;
        self.arm.read_vector(false, tau);
        self.arm.add_mass_times(qdd, tau)
    }
}

impl Dynamics for MujocoDynamics {
    fn name(&self) -> &'static str {
        NAME
    }

    fn dof(&self) -> usize {
        self.arm.dof()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.mass_matrix_into(q.as_slice(), m).map_err(engine)
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.bias_into(q.as_slice(), qd.as_slice(), b)
            .map_err(engine)
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.gravity_into(q.as_slice(), g).map_err(engine)
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.torque_into(q.as_slice(), qd.as_slice(), qdd.as_slice(), tau)
            .map_err(engine)
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.acceleration_into(q.as_slice(), qd.as_slice(), tau.as_slice(), qdd)
            .map_err(engine)
    }
}
