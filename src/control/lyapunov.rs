//! The Lyapunov equation (29) of Theorem 2: `ϱᵀΞ + Ξϱ = −ϑ`.
//!
//! `ϱ = [[0, 1], [−kp, −kd]]` is the closed-loop matrix of the error dynamics (24) and
//! `Θ = [0, 1]ᵀ`. The adaptive law (22) needs only `QᵀΞΘ = q·Ξ12 + q̇·Ξ22` per axis (errata
//! item 8), so the law keeps just the second column of `Ξ`.
//!
//! `ϑ` is "> 0" in the paper and never given (errata item 8); the natural choice, and our
//! default, is the identity. Then `Ξ12 = 1/(2kp)`, `Ξ22 = (1 + 1/kp)/(2kd)` — with the paper's
//! `kp = 5`, `kd = 8`: `Ξ = [[1.175, 0.1], [0.1, 0.075]]`.
//!
//! The solution is computed generally by vectorisation: with column-stacking `vec`,
//! `vec(ϱᵀΞ + Ξϱ) = (I ⊗ ϱᵀ + ϱᵀ ⊗ I) vec(Ξ)`, a 4×4 linear system solved by LU. `Ξ` is then
//! symmetrised (it is symmetric in exact arithmetic because `ϑ` is) and checked for positive
//! definiteness by a Cholesky factorisation; a non-Hurwitz `ϱ` (e.g. `kp ≤ 0`) gives a
//! singular system or an indefinite `Ξ` and an error.

use nalgebra::{Matrix2, Matrix4, Vector4};

/// `ϱ = [[0, 1], [−kp, −kd]]` of eq. (24).
pub fn error_dynamics_matrix(kp: f64, kd: f64) -> Matrix2<f64> {
    Matrix2::new(0.0, 1.0, -kp, -kd)
}

/// Solves `aᵀX + X a = −q` for symmetric `q`; returns `X`, checked symmetric positive definite.
pub fn solve_lyapunov(a: &Matrix2<f64>, q: &Matrix2<f64>) -> Result<Matrix2<f64>, String> {
    let at = a.transpose();
    let i2 = Matrix2::<f64>::identity();
    let k: Matrix4<f64> = i2.kronecker(&at) + at.kronecker(&i2);
    // Column-major storage of nalgebra matrices is exactly the column-stacking vec().
    let rhs = Vector4::from_column_slice((-q).as_slice());
    let sol = k.lu().solve(&rhs).ok_or_else(|| {
        format!(
            "The Lyapunov equation (29) has no unique solution for ϱ = {:?}: ϱ is not Hurwitz (check kp > 0 and kd > 0).",
            a.as_slice()
        )
    })?;
    let x = Matrix2::from_column_slice(sol.as_slice());
    let x = (x + x.transpose()) * 0.5;
    if !x.iter().all(|v| v.is_finite()) || x.cholesky().is_none() {
        return Err(format!(
            "The solution Ξ = [[{}, {}], [{}, {}]] of the Lyapunov equation (29) is not positive definite: the error dynamics ϱ is not Hurwitz (check kp > 0 and kd > 0).",
            x[(0, 0)],
            x[(0, 1)],
            x[(1, 0)],
            x[(1, 1)]
        ));
    }
    Ok(x)
}

/// `Ξ` of eq. (29) for the gains `kp` (1/s²), `kd` (1/s) with `ϑ = I` (errata item 8).
pub fn xi_for_gains(kp: f64, kd: f64) -> Result<Matrix2<f64>, String> {
    solve_lyapunov(&error_dynamics_matrix(kp, kd), &Matrix2::identity())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gains_satisfy_eq29_and_are_positive_definite() {
        let rho = error_dynamics_matrix(5.0, 8.0);
        let xi = xi_for_gains(5.0, 8.0).unwrap();
        let residual = rho.transpose() * xi + xi * rho + Matrix2::identity();
        assert!(residual.amax() < 1e-12, "residual {residual}");
        assert!(xi.symmetric_eigenvalues().iter().all(|&l| l > 0.0));
        // Closed form for ϑ = I.
        assert!((xi[(0, 1)] - 0.1).abs() < 1e-14);
        assert!((xi[(1, 1)] - 0.075).abs() < 1e-14);
        assert!((xi[(0, 0)] - 1.175).abs() < 1e-13);
    }

    #[test]
    fn other_gains_and_general_theta() {
        for (kp, kd) in [(1.0, 0.5), (400.0, 40.0), (0.01, 3.0)] {
            let rho = error_dynamics_matrix(kp, kd);
            let theta = Matrix2::new(2.0, 0.3, 0.3, 0.5);
            let xi = solve_lyapunov(&rho, &theta).unwrap();
            let residual = rho.transpose() * xi + xi * rho + theta;
            assert!(
                residual.amax() < 1e-12 * (1.0 + xi.amax()),
                "kp={kp} kd={kd}: {residual}"
            );
            assert!(xi.cholesky().is_some());
        }
    }

    #[test]
    fn non_hurwitz_gains_are_refused() {
        assert!(xi_for_gains(-1.0, 8.0).is_err());
        assert!(xi_for_gains(5.0, -8.0).is_err());
        assert!(xi_for_gains(5.0, 0.0).is_err());
    }
}
