//! xformOps to local matrices by USD's rules (UsdGeomXformable and Gf as USD 26.11 computes
//! them), so a scene file's local matrices are USD's bit for bit, not a clean re-derivation:
//!
//! - ops are applied in reverse `xformOpOrder`, `local = local · op` in USD's row-vector
//!   convention, from identity; an op whose matrix is exactly identity is skipped, and so is an
//!   adjacent pair of an op and its `!invert!` twin;
//! - rotations go through a half-angle quaternion, normalized, then to a matrix (`rotateXYZ`
//!   and friends multiply three 3×3 rotations; an inverse reverses the order and negates);
//! - `orient` takes angle `2·acos(clamp(w, -1, 1))` about the normalized imaginary part
//!   (identity when it is shorter than 1e-10), so a non-unit quaternion keeps USD's quirks;
//! - an inverse op negates a translation or an angle, inverts a scale per axis, inverts a
//!   matrix; a singular matrix gives `diag(FLT_MAX, FLT_MAX, FLT_MAX, 1)` and a warning;
//! - a value is widened to double before composing, whatever its precision.
//!
//! Matrices here are USD's `[row][column]`; [`to_glam`] keeps the 16 numbers in their order.

use glam::DMat4;
use hydra_core::sync::Arc;

/// An op's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpKind {
    /// `translate`.
    Translate,
    /// `scale`.
    Scale,
    /// `rotateX`.
    RotateX,
    /// `rotateY`.
    RotateY,
    /// `rotateZ`.
    RotateZ,
    /// `rotateXYZ`.
    RotateXyz,
    /// `rotateXZY`.
    RotateXzy,
    /// `rotateYXZ`.
    RotateYxz,
    /// `rotateYZX`.
    RotateYzx,
    /// `rotateZXY`.
    RotateZxy,
    /// `rotateZYX`.
    RotateZyx,
    /// `orient`.
    Orient,
    /// `transform`.
    Transform,
}

impl OpKind {
    /// The kind an op type name (`rotateXYZ`) names.
    pub fn parse(name: &str) -> Option<OpKind> {
        Some(match name {
            "translate" => OpKind::Translate,
            "scale" => OpKind::Scale,
            "rotateX" => OpKind::RotateX,
            "rotateY" => OpKind::RotateY,
            "rotateZ" => OpKind::RotateZ,
            "rotateXYZ" => OpKind::RotateXyz,
            "rotateXZY" => OpKind::RotateXzy,
            "rotateYXZ" => OpKind::RotateYxz,
            "rotateYZX" => OpKind::RotateYzx,
            "rotateZXY" => OpKind::RotateZxy,
            "rotateZYX" => OpKind::RotateZyx,
            "orient" => OpKind::Orient,
            "transform" => OpKind::Transform,
            _ => return None,
        })
    }
}

/// An op's value, widened to double.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpValue {
    /// A single-axis angle in degrees.
    Scalar(f64),
    /// A translation, scale or three angles.
    Vec3([f64; 3]),
    /// A quaternion: real part, imaginary part.
    Quat(f64, [f64; 3]),
    /// A matrix, USD's 16 row-major numbers.
    Matrix([f64; 16]),
}

/// A row-major 4×4 matrix as USD stores it.
pub type M4 = [[f64; 4]; 4];
type M3 = [[f64; 3]; 3];

const IDENTITY: M4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// USD's product `a · b`, each entry summed left to right.
fn mul4(a: &M4, b: &M4) -> M4 {
    let mut out = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            out[r][c] =
                a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c] + a[r][3] * b[3][c];
        }
    }
    out
}

fn mul3(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    out
}

/// `GfDegreesToRadians`, `GfRadiansToDegrees`.
fn radians(degrees: f64) -> f64 {
    degrees * (std::f64::consts::PI / 180.0)
}

fn degrees(radians: f64) -> f64 {
    radians * (180.0 / std::f64::consts::PI)
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `GfVec3d / s`: a multiplication by the reciprocal, as Gf does it.
fn div3(v: [f64; 3], s: f64) -> [f64; 3] {
    let inverse = 1.0 / s;
    [v[0] * inverse, v[1] * inverse, v[2] * inverse]
}

/// A rotation as USD keeps it: an axis (unit length, or normalized on the way in) and degrees.
#[derive(Clone, Copy)]
struct Rotation {
    axis: [f64; 3],
    angle: f64,
}

impl Rotation {
    /// `GfRotation::SetAxisAngle`.
    fn new(axis: [f64; 3], angle: f64) -> Rotation {
        let length_squared = dot3(axis, axis);
        let axis = if (length_squared - 1.0).abs() < 1e-10 {
            axis
        } else {
            // GfVec3d::Normalize: divides by the length, or by the epsilon below it.
            let length = length_squared.sqrt();
            div3(axis, if length > 1e-10 { length } else { 1e-10 })
        };
        Rotation { axis, angle }
    }

    /// `GfRotation(GfQuatd)` as USD 26.11 sets it: 2·acos(clamp(w)) about imag / |imag|.
    fn from_quat(real: f64, imaginary: [f64; 3]) -> Rotation {
        let length = dot3(imaginary, imaginary).sqrt();
        if length > 1e-10 {
            let half = real.clamp(-1.0, 1.0).acos();
            Rotation::new(div3(imaginary, length), 2.0 * degrees(half))
        } else {
            Rotation {
                axis: [1.0, 0.0, 0.0],
                angle: 0.0,
            }
        }
    }

    /// `GfRotation::GetQuat`: the half-angle quaternion, normalized (`GfQuatd::GetNormalized`:
    /// the real part divided, the imaginary part multiplied by the reciprocal).
    fn quat(&self) -> (f64, [f64; 3]) {
        let half = radians(self.angle) / 2.0;
        let (sin, cos) = half.sin_cos();
        let imaginary = [self.axis[0] * sin, self.axis[1] * sin, self.axis[2] * sin];
        let length = (dot3(imaginary, imaginary) + cos * cos).sqrt();
        if length < 1e-10 {
            return (1.0, [0.0; 3]);
        }
        (cos / length, div3(imaginary, length))
    }

    /// `_SetRotateFromQuat`: the 3×3 rotation of the normalized quaternion.
    fn matrix3(&self) -> M3 {
        let (r, i) = self.quat();
        [
            [
                1.0 - 2.0 * (i[1] * i[1] + i[2] * i[2]),
                2.0 * (i[0] * i[1] + i[2] * r),
                2.0 * (i[2] * i[0] - i[1] * r),
            ],
            [
                2.0 * (i[0] * i[1] - i[2] * r),
                1.0 - 2.0 * (i[2] * i[2] + i[0] * i[0]),
                2.0 * (i[1] * i[2] + i[0] * r),
            ],
            [
                2.0 * (i[2] * i[0] + i[1] * r),
                2.0 * (i[1] * i[2] - i[0] * r),
                1.0 - 2.0 * (i[1] * i[1] + i[0] * i[0]),
            ],
        ]
    }
}

fn with_rotation(m: &M3) -> M4 {
    let mut out = IDENTITY;
    for r in 0..3 {
        out[r][..3].copy_from_slice(&m[r]);
    }
    out
}

const X: [f64; 3] = [1.0, 0.0, 0.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];
const Z: [f64; 3] = [0.0, 0.0, 1.0];

/// The matrix of one op (USD's `UsdGeomXformOp::GetOpTransform`); the second value says why
/// the op could not be applied as authored, if it could not.
pub fn op_matrix(kind: OpKind, value: OpValue, inverse: bool) -> (M4, Option<String>) {
    match (kind, value) {
        (OpKind::Transform, OpValue::Matrix(m)) => {
            let m = rows(&m);
            if !inverse {
                return (m, None);
            }
            let (inverted, determinant) = inverse4(&m);
            let warning = (determinant.abs() < 1e-9).then(|| {
                "cannot invert a singular transform op: using diag(FLT_MAX, FLT_MAX, FLT_MAX, 1), as USD does".to_owned()
            });
            (inverted, warning)
        }
        (OpKind::RotateX | OpKind::RotateY | OpKind::RotateZ, OpValue::Scalar(angle)) => {
            let angle = if inverse { -angle } else { angle };
            let axis = match kind {
                OpKind::RotateX => X,
                OpKind::RotateY => Y,
                _ => Z,
            };
            (with_rotation(&Rotation::new(axis, angle).matrix3()), None)
        }
        (OpKind::Translate, OpValue::Vec3(v)) => {
            let v = if inverse { v.map(|x| -x) } else { v };
            let mut m = IDENTITY;
            m[3][..3].copy_from_slice(&v);
            (m, None)
        }
        (OpKind::Scale, OpValue::Vec3(v)) => {
            let v = if inverse { v.map(|x| 1.0 / x) } else { v };
            let mut m = IDENTITY;
            for (axis, s) in v.into_iter().enumerate() {
                m[axis][axis] = s;
            }
            (m, None)
        }
        (OpKind::Orient, OpValue::Quat(real, imaginary)) => {
            let mut rotation = Rotation::from_quat(real, imaginary);
            if inverse {
                rotation.angle = -rotation.angle;
            }
            (with_rotation(&rotation.matrix3()), None)
        }
        (_, OpValue::Vec3(v)) => {
            let v = if inverse { v.map(|x| -x) } else { v };
            let x = Rotation::new(X, v[0]).matrix3();
            let y = Rotation::new(Y, v[1]).matrix3();
            let z = Rotation::new(Z, v[2]).matrix3();
            let product = |a: &M3, b: &M3, c: &M3| mul3(&mul3(a, b), c);
            let m = match (kind, inverse) {
                (OpKind::RotateXyz, false) | (OpKind::RotateZyx, true) => product(&x, &y, &z),
                (OpKind::RotateXzy, false) | (OpKind::RotateYzx, true) => product(&x, &z, &y),
                (OpKind::RotateYxz, false) | (OpKind::RotateZxy, true) => product(&y, &x, &z),
                (OpKind::RotateYzx, false) | (OpKind::RotateXzy, true) => product(&y, &z, &x),
                (OpKind::RotateZxy, false) | (OpKind::RotateYxz, true) => product(&z, &x, &y),
                (OpKind::RotateZyx, false) | (OpKind::RotateXyz, true) => product(&z, &y, &x),
                _ => {
                    return (
                        IDENTITY,
                        Some(format!(
                            "{kind:?} does not take three values: identity used"
                        )),
                    );
                }
            };
            (with_rotation(&m), None)
        }
        (kind, value) => (
            IDENTITY,
            Some(format!(
                "{kind:?} does not take {value:?}: identity used, as USD does"
            )),
        ),
    }
}

fn rows(m: &[f64; 16]) -> M4 {
    let mut out = [[0.0; 4]; 4];
    for r in 0..4 {
        out[r].copy_from_slice(&m[r * 4..r * 4 + 4]);
    }
    out
}

/// A 4×4 inverse by cofactors and the determinant; a singular matrix gives
/// `diag(FLT_MAX, FLT_MAX, FLT_MAX, 1)` (`GfMatrix4d::GetInverse` with its zero epsilon).
fn inverse4(m: &M4) -> (M4, f64) {
    let a = |r: usize, c: usize| m[r][c];
    let s0 = a(0, 0) * a(1, 1) - a(1, 0) * a(0, 1);
    let s1 = a(0, 0) * a(1, 2) - a(1, 0) * a(0, 2);
    let s2 = a(0, 0) * a(1, 3) - a(1, 0) * a(0, 3);
    let s3 = a(0, 1) * a(1, 2) - a(1, 1) * a(0, 2);
    let s4 = a(0, 1) * a(1, 3) - a(1, 1) * a(0, 3);
    let s5 = a(0, 2) * a(1, 3) - a(1, 2) * a(0, 3);
    let c5 = a(2, 2) * a(3, 3) - a(3, 2) * a(2, 3);
    let c4 = a(2, 1) * a(3, 3) - a(3, 1) * a(2, 3);
    let c3 = a(2, 1) * a(3, 2) - a(3, 1) * a(2, 2);
    let c2 = a(2, 0) * a(3, 3) - a(3, 0) * a(2, 3);
    let c1 = a(2, 0) * a(3, 2) - a(3, 0) * a(2, 2);
    let c0 = a(2, 0) * a(3, 1) - a(3, 0) * a(2, 1);
    let determinant = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
    if determinant == 0.0 || !determinant.is_finite() {
        let max = f64::from(f32::MAX);
        let mut out = IDENTITY;
        for (i, row) in out.iter_mut().enumerate().take(3) {
            row[i] = max;
        }
        return (out, determinant);
    }
    let inv = 1.0 / determinant;
    let out = [
        [
            (a(1, 1) * c5 - a(1, 2) * c4 + a(1, 3) * c3) * inv,
            (-a(0, 1) * c5 + a(0, 2) * c4 - a(0, 3) * c3) * inv,
            (a(3, 1) * s5 - a(3, 2) * s4 + a(3, 3) * s3) * inv,
            (-a(2, 1) * s5 + a(2, 2) * s4 - a(2, 3) * s3) * inv,
        ],
        [
            (-a(1, 0) * c5 + a(1, 2) * c2 - a(1, 3) * c1) * inv,
            (a(0, 0) * c5 - a(0, 2) * c2 + a(0, 3) * c1) * inv,
            (-a(3, 0) * s5 + a(3, 2) * s2 - a(3, 3) * s1) * inv,
            (a(2, 0) * s5 - a(2, 2) * s2 + a(2, 3) * s1) * inv,
        ],
        [
            (a(1, 0) * c4 - a(1, 1) * c2 + a(1, 3) * c0) * inv,
            (-a(0, 0) * c4 + a(0, 1) * c2 - a(0, 3) * c0) * inv,
            (a(3, 0) * s4 - a(3, 1) * s2 + a(3, 3) * s0) * inv,
            (-a(2, 0) * s4 + a(2, 1) * s2 - a(2, 3) * s0) * inv,
        ],
        [
            (-a(1, 0) * c3 + a(1, 1) * c1 - a(1, 2) * c0) * inv,
            (a(0, 0) * c3 - a(0, 1) * c1 + a(0, 2) * c0) * inv,
            (-a(3, 0) * s3 + a(3, 1) * s1 - a(3, 2) * s0) * inv,
            (a(2, 0) * s3 - a(2, 1) * s1 + a(2, 2) * s0) * inv,
        ],
    ];
    (out, determinant)
}

/// One op of a prim's `xformOpOrder`: its attribute name (without `!invert!`), kind, whether
/// it is inverted, and its value at the time being evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct Op {
    /// The attribute (`xformOp:translate:pivot`); shared, since ops are built at every query.
    pub attribute: Arc<str>,
    /// The kind.
    pub kind: OpKind,
    /// `!invert!`.
    pub inverse: bool,
    /// The value.
    pub value: OpValue,
}

/// The local matrix of `ops` (in `xformOpOrder`), by the rules of the module docs, with the
/// warnings of the ops that could not be applied as authored.
pub fn local_matrix(ops: &[Op]) -> (M4, Vec<String>) {
    let mut local = IDENTITY;
    let mut warnings = Vec::new();
    let mut i = ops.len();
    while i > 0 {
        let op = &ops[i - 1];
        // An op and its inverse twin, adjacent: they cancel exactly and are skipped.
        if i >= 2 {
            let before = &ops[i - 2];
            if before.attribute == op.attribute && before.inverse != op.inverse {
                i -= 2;
                continue;
            }
        }
        let (matrix, warning) = op_matrix(op.kind, op.value, op.inverse);
        warnings.extend(warning);
        if matrix != IDENTITY {
            local = mul4(&local, &matrix);
        }
        i -= 1;
    }
    (local, warnings)
}

/// A USD row-major matrix as glam's `DMat4` holding the same 16 numbers in the same order.
pub fn to_glam(m: &M4) -> DMat4 {
    let mut numbers = [0.0; 16];
    for r in 0..4 {
        numbers[r * 4..r * 4 + 4].copy_from_slice(&m[r]);
    }
    DMat4::from_cols_array(&numbers)
}

/// The precision an op's value is authored in: interpolation rounds to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// `half`.
    Half,
    /// `float`.
    Float,
    /// `double`.
    Double,
}

impl Precision {
    /// The precision a name (`float`) names.
    pub fn parse(name: &str) -> Option<Precision> {
        Some(match name {
            "half" => Precision::Half,
            "float" => Precision::Float,
            "double" => Precision::Double,
            _ => return None,
        })
    }
}

/// USD's linear interpolation of one component: `(1 - α)·a + α·b`, in double; for a vector of
/// floats each term is rounded to float before the float sum (GfVec3f's scalar product), for a
/// float scalar only the result is.
fn lerp(alpha: f64, a: f64, b: f64, precision: Precision, in_vector: bool) -> f64 {
    match precision {
        Precision::Double => (1.0 - alpha) * a + alpha * b,
        _ if in_vector => f64::from(((1.0 - alpha) * a) as f32 + (alpha * b) as f32),
        _ => f64::from(((1.0 - alpha) * a + alpha * b) as f32),
    }
}

/// `GfSlerp` in the quaternion's precision: a plain lerp (not renormalized) when the two are
/// within 1e-5 of parallel, the shorter arc otherwise.
fn slerp(
    alpha: f64,
    q0: (f64, [f64; 3]),
    q1: (f64, [f64; 3]),
    precision: Precision,
) -> (f64, [f64; 3]) {
    if precision == Precision::Double {
        let mut cos = dot3(q0.1, q1.1) + q0.0 * q1.0;
        let flip = cos < 0.0;
        if flip {
            cos = -cos;
        }
        let (scale0, mut scale1) = if 1.0 - cos > 0.00001 {
            let theta = cos.acos();
            let sin = theta.sin();
            (
                ((1.0 - alpha) * theta).sin() / sin,
                (alpha * theta).sin() / sin,
            )
        } else {
            (1.0 - alpha, alpha)
        };
        if flip {
            scale1 = -scale1;
        }
        let mix = |a: f64, b: f64| scale0 * a + scale1 * b;
        return (
            mix(q0.0, q1.0),
            [
                mix(q0.1[0], q1.1[0]),
                mix(q0.1[1], q1.1[1]),
                mix(q0.1[2], q1.1[2]),
            ],
        );
    }
    let f = |x: f64| x as f32;
    let (r0, i0, r1, i1) = (f(q0.0), q0.1.map(f), f(q1.0), q1.1.map(f));
    let mut cos = i0[0] * i1[0] + i0[1] * i1[1] + i0[2] * i1[2] + r0 * r1;
    let flip = cos < 0.0;
    if flip {
        cos = -cos;
    }
    let (scale0, mut scale1) = if 1.0 - cos > 0.00001 {
        let theta = cos.acos();
        let sin = theta.sin();
        (
            (((1.0 - alpha) * f64::from(theta)).sin() / f64::from(sin)) as f32,
            ((alpha * f64::from(theta)).sin() / f64::from(sin)) as f32,
        )
    } else {
        ((1.0 - alpha) as f32, alpha as f32)
    };
    if flip {
        scale1 = -scale1;
    }
    let mix = |a: f32, b: f32| f64::from(scale0 * a + scale1 * b);
    (
        mix(r0, r1),
        [mix(i0[0], i1[0]), mix(i0[1], i1[1]), mix(i0[2], i1[2])],
    )
}

/// The value of an op's time samples at `time`, by USD's rules: held outside the samples and
/// at a sample; between two samples closer than 1e-6 the lower is held; otherwise each kind
/// interpolates as USD does (linearly per component, quaternions by `GfSlerp`, matrices
/// component by component).
pub fn sample(samples: &[(f64, OpValue)], precision: Precision, time: f64) -> Option<OpValue> {
    let (first, last) = (samples.first()?, samples.last()?);
    if time <= first.0 {
        return Some(first.1);
    }
    if time >= last.0 {
        return Some(last.1);
    }
    let upper_at = samples.partition_point(|(t, _)| *t <= time);
    let (lower, upper) = (samples[upper_at - 1], samples[upper_at]);
    if lower.0 == time || (upper.0 - lower.0).abs() < 1e-6 {
        return Some(lower.1);
    }
    let alpha = (time - lower.0) / (upper.0 - lower.0);
    Some(match (lower.1, upper.1) {
        (OpValue::Scalar(a), OpValue::Scalar(b)) => {
            OpValue::Scalar(lerp(alpha, a, b, precision, false))
        }
        (OpValue::Vec3(a), OpValue::Vec3(b)) => OpValue::Vec3([
            lerp(alpha, a[0], b[0], precision, true),
            lerp(alpha, a[1], b[1], precision, true),
            lerp(alpha, a[2], b[2], precision, true),
        ]),
        (OpValue::Quat(ra, ia), OpValue::Quat(rb, ib)) => {
            let (r, i) = slerp(alpha, (ra, ia), (rb, ib), precision);
            OpValue::Quat(r, i)
        }
        (OpValue::Matrix(a), OpValue::Matrix(b)) => {
            let mut m = [0.0; 16];
            for (k, entry) in m.iter_mut().enumerate() {
                *entry = (1.0 - alpha) * a[k] + alpha * b[k];
            }
            OpValue::Matrix(m)
        }
        // Samples of different kinds do not interpolate: the lower one holds.
        (held, _) => held,
    })
}
