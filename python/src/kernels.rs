//! The kernels, in Pinocchio's words, and the one function that computes a
//! kernel at one state: a single call and every row of a batch go through
//! [`Kernel::at`], so they give bit-identical results.

use armcheck::ArmModel;
use armcheck::dynamics::{Dynamics, DynamicsError};
use armcheck::kinematics::{body_poses, point_jacobian, tool_pose};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Point3};

use crate::input::States;

/// A kernel of the Python API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// τ = RNEA(q, v, a).
    Rnea,
    /// The full symmetric M(q) (CRBA in the recursive model).
    Crba,
    /// q̈ = ABA(q, v, τ).
    Aba,
    /// G(q) (Pinocchio's `computeGeneralizedGravity`).
    Gravity,
    /// C(q, v) v + G(q) (Pinocchio's `nonLinearEffects`).
    NonlinearEffects,
    /// C(q, v) with C v the bias (Pinocchio's `computeCoriolisMatrix`).
    CoriolisMatrix,
    /// ∂τ/∂q and ∂τ/∂v of RNEA(q, v, a), stacked 2 × nq × nq (Pinocchio's
    /// `computeRNEADerivatives`).
    RneaDerivatives,
    /// ∂q̈/∂q, ∂q̈/∂v and ∂q̈/∂τ = M⁻¹ of ABA(q, v, τ), stacked 3 × nq × nq
    /// (Pinocchio's `computeABADerivatives`).
    AbaDerivatives,
    /// M(q)⁻¹, full and symmetric (Pinocchio's `computeMinverse`).
    Minverse,
    /// The tool frame's pose, 4 × 4 homogeneous.
    Fk,
    /// The tool frame's geometric Jacobian, 6 × nq, `[linear; angular]` in world axes.
    Jacobian,
}

impl Kernel {
    /// The shape of one state's result, for a chain of `n` joints.
    pub(crate) fn shape(self, n: usize) -> Vec<usize> {
        match self {
            Kernel::Rnea | Kernel::Aba | Kernel::Gravity | Kernel::NonlinearEffects => vec![n],
            Kernel::Crba | Kernel::CoriolisMatrix | Kernel::Minverse => vec![n, n],
            Kernel::RneaDerivatives => vec![2, n, n],
            Kernel::AbaDerivatives => vec![3, n, n],
            Kernel::Fk => vec![4, 4],
            Kernel::Jacobian => vec![6, n],
        }
    }

    /// Computes the kernel at state `k` of `states` into `out` (one state's
    /// result, row-major), with the model `dynamics` of `arm` and buffers
    /// `s`. Allocates nothing.
    pub(crate) fn at(
        self,
        dynamics: &mut dyn Dynamics,
        arm: &ArmModel,
        s: &mut Scratch,
        states: &States<'_>,
        k: usize,
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        for (x, view) in s.x.iter_mut().zip(&states.views) {
            x.iter_mut()
                .zip(view.row(k))
                .for_each(|(to, from)| *to = *from);
        }
        let [x0, x1, x2] = &mut s.x;
        match self {
            Kernel::Rnea => {
                dynamics.inverse_dynamics_unchecked(x0, x1, x2, &mut s.vector)?;
                out.copy_from_slice(s.vector.as_slice());
            }
            Kernel::Aba => {
                dynamics.forward_dynamics_unchecked(x0, x1, x2, &mut s.vector)?;
                out.copy_from_slice(s.vector.as_slice());
            }
            Kernel::Gravity => {
                dynamics.gravity_unchecked(x0, &mut s.vector)?;
                out.copy_from_slice(s.vector.as_slice());
            }
            Kernel::NonlinearEffects => {
                x2.fill(0.0);
                dynamics.inverse_dynamics_unchecked(x0, x1, x2, &mut s.vector)?;
                out.copy_from_slice(s.vector.as_slice());
            }
            Kernel::Crba => {
                dynamics.mass_matrix_unchecked(x0, &mut s.matrix)?;
                rows_into(&s.matrix, out);
            }
            Kernel::CoriolisMatrix => {
                dynamics.coriolis_matrix_unchecked(x0, x1, &mut s.matrix)?;
                rows_into(&s.matrix, out);
            }
            Kernel::RneaDerivatives => {
                let [first, second, _] = &mut s.matrices;
                dynamics.rnea_derivatives_unchecked((x0, x1, x2), first, second)?;
                let (a, b) = out.split_at_mut(first.len());
                rows_into(first, a);
                rows_into(second, b);
            }
            Kernel::AbaDerivatives => {
                let [first, second, third] = &mut s.matrices;
                dynamics.aba_derivatives_unchecked((x0, x1, x2), (first, second, third))?;
                for (m, piece) in s
                    .matrices
                    .iter()
                    .zip(out.chunks_exact_mut(x0.len() * x0.len()))
                {
                    rows_into(m, piece);
                }
            }
            Kernel::Minverse => {
                dynamics.minverse_unchecked(x0, &mut s.matrix)?;
                rows_into(&s.matrix, out);
            }
            Kernel::Fk => rows_into(&tool_pose(arm, x0).to_homogeneous(), out),
            Kernel::Jacobian => {
                body_poses(arm, x0, &mut s.poses);
                point_jacobian(arm, &s.poses, arm.dof(), &s.tool_point, &mut s.jacobian);
                rows_into(&s.jacobian, out);
            }
        }
        Ok(())
    }
}

/// Writes `m` into `out` row by row (NumPy's C order).
fn rows_into<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
    out: &mut [f64],
) {
    let cols = m.ncols();
    for (i, row) in out.chunks_exact_mut(cols).enumerate() {
        for (j, value) in row.iter_mut().enumerate() {
            *value = m[(i, j)];
        }
    }
}

/// One thread's buffers for one arm: the inputs of a state and the outputs.
pub(crate) struct Scratch {
    /// q and the other inputs (v, then a or τ) of one state.
    x: [DVector<f64>; 3],
    vector: DVector<f64>,
    matrix: DMatrix<f64>,
    /// The derivative kernels' matrices.
    matrices: [DMatrix<f64>; 3],
    jacobian: Matrix6xX<f64>,
    poses: Vec<Isometry3<f64>>,
    /// The tool frame's origin in the last body's frame.
    tool_point: Point3<f64>,
}

impl Scratch {
    /// Buffers for `arm`.
    pub(crate) fn new(arm: &ArmModel) -> Self {
        let n = arm.dof();
        Scratch {
            x: std::array::from_fn(|_| DVector::zeros(n)),
            vector: DVector::zeros(n),
            matrix: DMatrix::zeros(n, n),
            matrices: std::array::from_fn(|_| DMatrix::zeros(n, n)),
            jacobian: Matrix6xX::zeros(n),
            poses: vec![Isometry3::identity(); n + 1],
            tool_point: Point3::from(arm.tool().translation.vector),
        }
    }
}
