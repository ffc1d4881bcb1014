//! The assembled Newton Jacobian against central differences of the
//! right-hand side.

use bloodflow1d::numerics::newton::SteadyProblem;

/// (largest |J - FD|, largest |FD|) over the first `n` rows and columns
/// of the Jacobian of `problem` at (t, u), with the relative step 1e-6
/// (central differences good to about 1e-5 of the entries).
pub fn against_differences<P: SteadyProblem<f64>>(
    problem: &mut P,
    t: f64,
    u: &[f64],
    n: usize,
) -> (f64, f64) {
    let mut triplets = Vec::new();
    problem.jacobian_into(t, u, &mut triplets).unwrap();
    let mut dense = vec![0.0; n * n];
    for (i, j, v) in triplets {
        if i < n && j < n {
            dense[i * n + j] += v;
        }
    }
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for j in 0..n {
        let h = 1e-6 * u[j].abs().max(1e-6);
        let (mut up, mut dn) = (u.to_vec(), u.to_vec());
        up[j] += h;
        dn[j] -= h;
        let (mut rp, mut rm) = (vec![0.0; u.len()], vec![0.0; u.len()]);
        problem.rhs(t, &up, &mut rp).unwrap();
        problem.rhs(t, &dn, &mut rm).unwrap();
        for i in 0..n {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            scale = scale.max(fd.abs());
            worst = worst.max((fd - dense[i * n + j]).abs());
        }
    }
    (worst, scale)
}
