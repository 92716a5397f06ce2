//! Pure helpers that the scene's reader, renderer, textures and simulator
//! share: the look-at rotation and the seed hash. A leaf module: the others
//! import it rather than each other.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The camera-to-world rotation of a camera at `position` whose optical
/// axis (z) points at `target` and whose y axis points away from `up`
/// (camera x = z cross up, y = z cross x). `None` if the target is at the
/// position or straight along `up`.
pub fn look_at(position: &Vector3<f64>, target: &Vector3<f64>, up: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let z = target - position;
    if z.norm() < 1e-9 {
        return None;
    }
    let z = z.normalize();
    let x = z.cross(up);
    if x.norm() < 1e-6 {
        return None;
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let m = Matrix3::from_columns(&[x, y, z]);
    Some(UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)))
}

/// The splitmix64 finaliser, for seed derivation.
pub(crate) fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
