//! Spatial (6D) vector algebra in Featherstone's Plücker coordinates, angular part
//! first: a motion vector is `[ω; v_O]`, a force vector is `[n_O; f]`, both about the
//! origin `O` of the frame they are expressed in (*Rigid Body Dynamics Algorithms*,
//! ch. 2). Plain `nalgebra` 6-vectors and 6×6 matrices are used; the aliases below only
//! name which kind of quantity a value is.

use nalgebra::{IsometryMatrix3, Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion vector `[ω; v_O]` (velocity, acceleration, joint axis).
pub type Motion = Vector6<f64>;

/// A spatial force vector `[n_O; f]` (wrench about the frame origin).
pub type Force = Vector6<f64>;

/// A Plücker transform for motion vectors, `ᴮX_A`: maps `A` coordinates to `B`
/// coordinates. The matching force transform is `ᴬX_B^* = (ᴮX_A)ᵀ` (Table 2.2).
pub type Transform = Matrix6<f64>;

/// A spatial inertia: maps a motion (velocity) vector to a force (momentum) vector.
pub type Inertia = Matrix6<f64>;

/// The 3×3 cross-product matrix `a×`, so that `skew(a) * b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Angular part (first three components) of a spatial vector.
pub fn angular(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

/// Linear part (last three components) of a spatial vector.
pub fn linear(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

/// Assembles a 6×6 matrix from its four 3×3 blocks `[[a, b], [c, d]]`.
fn blocks(a: &Matrix3<f64>, b: &Matrix3<f64>, c: &Matrix3<f64>, d: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

/// The motion cross-product operator `v×` (Table 2.2): `crm(v) * m = v × m`, the rate of
/// change of a motion vector `m` fixed in a body moving with velocity `v`.
pub fn crm(v: &Motion) -> Matrix6<f64> {
    let w = skew(&angular(v));
    let u = skew(&linear(v));
    blocks(&w, &Matrix3::zeros(), &u, &w)
}

/// The force cross-product operator `v×* = −(v×)ᵀ` (Table 2.2): `crf(v) * f = v ×* f`.
pub fn crf(v: &Motion) -> Matrix6<f64> {
    -crm(v).transpose()
}

/// The motion transform `ᴬX_B` from the pose of frame `B` in frame `A`
/// (`p_A = R p_B + t`): `[[R, 0], [t× R, R]]` (the inverse of Table 2.2's `ᴮX_A = [[E, 0], [−E r×, E]]`).
/// For the opposite direction pass `pose.inverse()`.
pub fn motion_transform(pose: &IsometryMatrix3<f64>) -> Transform {
    let r = pose.rotation.matrix();
    let t = pose.translation.vector;
    blocks(r, &Matrix3::zeros(), &(skew(&t) * r), r)
}

/// The spatial inertia of a link from its ten standard parameters
/// `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]` about the frame origin
/// (eq. 2.63 with `h = m c` and `I_o = I_c + m c× c×ᵀ`): `[[I_o, h×], [h×ᵀ, m E]]`.
pub fn spatial_inertia(params: &[f64; 10]) -> Inertia {
    let [m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz] = *params;
    let io = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let h = skew(&Vector3::new(hx, hy, hz));
    blocks(&io, &h, &h.transpose(), &(Matrix3::identity() * m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Translation3};

    fn pose() -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::new(0.3, -1.2, 0.7),
            Rotation3::from_euler_angles(0.4, -0.9, 2.1),
        )
    }

    #[test]
    fn transforms_compose_and_invert() {
        let p = pose();
        let x = motion_transform(&p) * motion_transform(&p.inverse());
        assert!((x - Matrix6::identity()).norm() < 1e-14);
    }

    #[test]
    fn motion_transform_moves_a_point_velocity() {
        // A pure rotation ω about B's origin gives A-origin velocity t × ω.
        let p = pose();
        let w = Vector3::new(0.2, 0.5, -0.1);
        let v = motion_transform(&p) * Motion::new(w.x, w.y, w.z, 0.0, 0.0, 0.0);
        let w_a = p.rotation * w;
        let expected = p.translation.vector.cross(&w_a);
        assert!((angular(&v) - w_a).norm() < 1e-14);
        assert!((linear(&v) - expected).norm() < 1e-14);
    }

    #[test]
    fn crf_is_dual_of_crm() {
        let v = Motion::new(0.1, -0.4, 0.3, 1.0, 0.2, -0.7);
        let m = Motion::new(-0.5, 0.6, 0.2, 0.1, -0.3, 0.9);
        let f = Force::new(0.3, 0.1, -0.2, 0.4, 0.8, -0.6);
        // (v × m) · f = −m · (v ×* f)
        let lhs = (crm(&v) * m).dot(&f);
        let rhs = -m.dot(&(crf(&v) * f));
        assert!((lhs - rhs).abs() < 1e-14);
        assert!((crm(&v) * v).norm() < 1e-15);
    }

    #[test]
    fn spatial_inertia_gives_momentum_about_origin() {
        // A point mass m at c moving with velocity v_O = 0, ω: momentum m ω × c,
        // angular momentum about O: m c × (ω × c).
        let (m, c) = (2.0, Vector3::new(0.3, -0.2, 0.5));
        let cc = c.dot(&c);
        let io = (Matrix3::identity() * cc - c * c.transpose()) * m;
        let params = [
            m,
            m * c.x,
            m * c.y,
            m * c.z,
            io[(0, 0)],
            io[(0, 1)],
            io[(0, 2)],
            io[(1, 1)],
            io[(1, 2)],
            io[(2, 2)],
        ];
        let w = Vector3::new(0.7, -0.1, 0.4);
        let h = spatial_inertia(&params) * Motion::new(w.x, w.y, w.z, 0.0, 0.0, 0.0);
        assert!((angular(&h) - c.cross(&w.cross(&c)) * m).norm() < 1e-14);
        assert!((linear(&h) - w.cross(&c) * m).norm() < 1e-14);
    }
}
