//! A small rasterizer over what the reference render delegate holds, so a user can see a
//! synced scene: every visible mesh (implicit surfaces arrive tessellated) is drawn with a
//! z-buffer in perspective, from a camera the scene synced or from a framing one, flat-shaded
//! by the bound material's `diffuseColor` (its surface shader's value), else the prim's
//! `displayColor` (per face: the constant or uniform colour, the mean of its vertices' or face
//! vertices'), else a colour per material (per prim when unbound). Back faces of a
//! single-sided mesh are culled (front per `orientation`, flipped by a mirroring transform);
//! a `doubleSided` mesh shows both.
//!
//! Limits: no clipping against the near plane (a triangle with a vertex behind it is
//! skipped), no textures (a `diffuseColor` connected to one falls back to `displayColor`), no
//! lights of the scene (a headlight shades).

use glam::{DMat4, DVec3, Vec3};
use hydra_core::path::Path;
use hydra_core::value::Value;

use crate::reference::{GeometryState, ReferenceScene};

/// An RGBA image, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, 4 bytes each.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let at = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[at],
            self.rgba[at + 1],
            self.rgba[at + 2],
            self.rgba[at + 3],
        ]
    }
}

/// The background colour.
pub const BACKGROUND: [u8; 4] = [24, 24, 28, 255];

/// Why a render could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The camera asked for is not a camera the render delegate holds.
    #[error("no camera {path} in the synced scene")]
    NoSuchCamera {
        /// The path.
        path: Path,
    },
    /// A zero-sized image.
    #[error("the image size {width}x{height} has no pixels")]
    EmptyImage {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
}

/// A colour for `key` (a material or prim path): stable across runs, well apart from the
/// background.
fn palette(key: &Path) -> Vec3 {
    let text = key.to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let hue = (hash % 360) as f32;
    let (r, g, b) = hsv(hue, 0.65, 0.95);
    Vec3::new(r, g, b)
}

fn hsv(hue: f32, saturation: f32, value: f32) -> (f32, f32, f32) {
    let c = value * saturation;
    let x = c * (1.0 - ((hue / 60.0) % 2.0 - 1.0).abs());
    let m = value - c;
    let (r, g, b) = match hue as u32 / 60 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    (r + m, g + m, b + m)
}

/// One triangle to draw, in world space.
struct Triangle {
    corners: [DVec3; 3],
    colour: Vec3,
    /// For a single-sided face: +1 if its front is the counter-clockwise side of `corners`
    /// (a right-handed face in a transform that does not mirror), -1 if the clockwise side.
    front: Option<f64>,
}

/// The `diffuseColor` of the surface shader of `material`, if it is a value (not connected
/// to a texture or reader).
fn material_colour(scene: &ReferenceScene, material: &Path) -> Option<Vec3> {
    let t = hydra_core::tokens::tokens();
    let network = scene.states.get(material)?.network.as_ref()?;
    let (_, node, _) = network
        .terminals
        .iter()
        .find(|(name, _, _)| *name == t.surface)?;
    let node = network.nodes.iter().find(|n| n.name == *node)?;
    node.parameters
        .iter()
        .find(|(name, _)| *name == t.diffuse_color)
        .and_then(|(_, value)| match value {
            Value::Vec3f(colour) => Some(*colour),
            _ => None,
        })
}

/// The colour of face `face` (corners `corners`, face-vertex range `range`) from a
/// `displayColor` primvar: the one colour, the face's, or the mean of its corners'.
fn display_colour(
    geometry: &GeometryState,
    face: usize,
    corners: &[i32],
    range: std::ops::Range<usize>,
) -> Option<Vec3> {
    let t = hydra_core::tokens::tokens();
    let Value::Vec3fArray(colours) = &geometry.display_color else {
        return None;
    };
    let interpolation = geometry.display_color_interpolation;
    let mean = |picked: Vec<Option<&Vec3>>| -> Option<Vec3> {
        let picked: Option<Vec<&Vec3>> = picked.into_iter().collect();
        let picked = picked.filter(|p| !p.is_empty())?;
        Some(picked.iter().copied().sum::<Vec3>() / picked.len() as f32)
    };
    match interpolation {
        i if i == t.constant => colours.first().copied(),
        i if i == t.uniform => colours.get(face).copied(),
        i if i == t.vertex || i == t.varying => mean(
            corners
                .iter()
                .map(|&c| usize::try_from(c).ok().and_then(|c| colours.get(c)))
                .collect(),
        ),
        i if i == t.face_varying => mean(range.map(|k| colours.get(k)).collect()),
        _ => None,
    }
}

/// Every visible mesh's triangles, coloured by the bound material's `diffuseColor`, else the
/// `displayColor` primvar, else a colour per material (per prim when unbound).
fn triangles(scene: &ReferenceScene) -> Vec<Triangle> {
    let mut out = Vec::new();
    for (id, geometry) in &scene.geometry {
        let Value::Vec3fArray(points) = &geometry.points else {
            continue;
        };
        if !geometry.visible {
            continue;
        }
        let material = geometry.material.as_ref();
        let fixed = material.and_then(|m| material_colour(scene, m));
        let fallback = palette(material.unwrap_or(id));
        let left_handed = geometry.orientation == hydra_core::tokens::tokens().left_handed;
        let mirrored = geometry.transform.determinant() < 0.0;
        let front =
            (!geometry.double_sided).then_some(if left_handed != mirrored { -1.0 } else { 1.0 });
        let world: Vec<DVec3> = points
            .iter()
            .map(|p| geometry.transform.transform_point3(p.as_dvec3()))
            .collect();
        let mut start = 0usize;
        for (face, &count) in geometry.counts.iter().enumerate() {
            let count = count.max(0) as usize;
            let range = start..start + count;
            let Some(corners) = geometry.indices.get(range.clone()) else {
                break;
            };
            start += count;
            let colour = fixed
                .or_else(|| display_colour(geometry, face, corners, range))
                .unwrap_or(fallback);
            let corner = |k: usize| {
                usize::try_from(corners[k])
                    .ok()
                    .and_then(|i| world.get(i))
                    .copied()
            };
            for k in 1..count.saturating_sub(1) {
                if let (Some(a), Some(b), Some(c)) = (corner(0), corner(k), corner(k + 1)) {
                    out.push(Triangle {
                        corners: [a, b, c],
                        colour,
                        front,
                    });
                }
            }
        }
    }
    out
}

/// Renders what `scene` holds at `width` x `height`, through `camera` (a camera sprim of the
/// scene) or a camera framing every visible mesh.
pub fn render(
    scene: &ReferenceScene,
    camera: Option<&Path>,
    width: u32,
    height: u32,
) -> Result<Image, RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::EmptyImage { width, height });
    }
    let triangles = triangles(scene);
    let aspect = f64::from(width) / f64::from(height);
    let (camera_world, vertical_fov) = match camera {
        Some(path) => {
            let state = scene
                .states
                .get(path)
                .filter(|s| s.ty == hydra_core::tokens::tokens().camera)
                .ok_or_else(|| RenderError::NoSuchCamera { path: path.clone() })?;
            let focal = match state.parameter {
                Value::Float(f) if f > 0.0 => f64::from(f),
                Value::Double(f) if f > 0.0 => f,
                _ => 50.0,
            };
            // The camera's vertical aperture; 24 where it has none (USD's fallback is 15.29;
            // a legacy delegate that serves no parameters frames more with 24).
            let aperture = match state.vertical_aperture {
                Value::Float(a) if a > 0.0 => f64::from(a),
                Value::Double(a) if a > 0.0 => a,
                _ => 24.0,
            };
            (state.transform, 2.0 * (aperture / 2.0 / focal).atan())
        }
        None => (
            framing(&triangles, 45f64.to_radians(), aspect),
            45f64.to_radians(),
        ),
    };
    let view = camera_world.inverse();
    let f = 1.0 / (vertical_fov / 2.0).tan();
    let mut depth = vec![f64::INFINITY; (width * height) as usize];
    let mut image = Image {
        width,
        height,
        rgba: BACKGROUND.repeat((width * height) as usize),
    };
    let eye = camera_world.transform_point3(DVec3::ZERO);
    for triangle in &triangles {
        let corners = &triangle.corners;
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        let toward = (eye - corners[0]).normalize_or_zero();
        if let Some(front) = triangle.front
            && front * normal.dot(toward) <= 0.0
        {
            continue;
        }
        let view_space = corners.map(|p| view.transform_point3(p));
        if view_space.iter().any(|v| v.z > -1e-3 || !v.is_finite()) {
            continue;
        }
        let screen = view_space.map(|v| {
            let x = f / aspect * v.x / -v.z;
            let y = f * v.y / -v.z;
            DVec3::new(
                (x + 1.0) / 2.0 * f64::from(width),
                (1.0 - y) / 2.0 * f64::from(height),
                -v.z,
            )
        });
        let light = normal.normalize_or_zero().dot(toward).abs() as f32;
        let shade = triangle.colour * (0.25 + 0.75 * light);
        let rgba = [
            (shade.x.clamp(0.0, 1.0) * 255.0) as u8,
            (shade.y.clamp(0.0, 1.0) * 255.0) as u8,
            (shade.z.clamp(0.0, 1.0) * 255.0) as u8,
            255,
        ];
        fill(&mut image, &mut depth, &screen, rgba);
    }
    Ok(image)
}

/// A camera looking down -Z at the centre of the triangles' bounds, far enough back to see
/// them all.
fn framing(triangles: &[Triangle], fov: f64, aspect: f64) -> DMat4 {
    let points = triangles
        .iter()
        .flat_map(|t| t.corners.iter())
        .filter(|p| p.is_finite());
    let (min, max) = points.fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    if !min.is_finite() || !max.is_finite() {
        return DMat4::from_translation(DVec3::new(0.0, 0.0, 10.0));
    }
    let centre = (min + max) / 2.0;
    let extent = (max - min) / 2.0;
    let half = (fov / 2.0).tan();
    let distance = (extent.y / half).max(extent.x / (half * aspect)).max(1e-3) * 1.2 + extent.z;
    DMat4::from_translation(centre + DVec3::new(0.0, 0.0, distance.max(1e-3)))
}

/// Fills one screen-space triangle with the z-buffer test.
fn fill(image: &mut Image, depth: &mut [f64], screen: &[DVec3; 3], rgba: [u8; 4]) {
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let lo = screen
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |m, p| m.min(*p));
    let hi = screen
        .iter()
        .fold(DVec3::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
    let (x0, x1) = (
        lo.x.max(0.0).floor() as u32,
        hi.x.min(w - 1.0).ceil().max(0.0) as u32,
    );
    let (y0, y1) = (
        lo.y.max(0.0).floor() as u32,
        hi.y.min(h - 1.0).ceil().max(0.0) as u32,
    );
    let edge =
        |a: DVec3, b: DVec3, x: f64, y: f64| (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
    let area = edge(screen[0], screen[1], screen[2].x, screen[2].y);
    if area.abs() < 1e-12 {
        return;
    }
    for y in y0..=y1.min(image.height - 1) {
        for x in x0..=x1.min(image.width - 1) {
            let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let w0 = edge(screen[1], screen[2], px, py) / area;
            let w1 = edge(screen[2], screen[0], px, py) / area;
            let w2 = edge(screen[0], screen[1], px, py) / area;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * screen[0].z + w1 * screen[1].z + w2 * screen[2].z;
            let at = (y * image.width + x) as usize;
            if z < depth[at] {
                depth[at] = z;
                image.rgba[at * 4..at * 4 + 4].copy_from_slice(&rgba);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydra_core::sync::Arc;
    use hydra_core::token::Token;
    use hydra_core::tokens::tokens;

    /// A unit quad at the origin in the XY plane, counter-clockwise seen from +Z (where the
    /// framing camera looks from).
    fn quad(transform: DMat4, orientation: Token, double_sided: bool) -> ReferenceScene {
        let t = tokens();
        let geometry = GeometryState {
            ty: t.mesh,
            counts: vec![4],
            indices: vec![0, 1, 2, 3],
            points: Value::Vec3fArray(Arc::from(vec![
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(-1.0, 1.0, 0.0),
            ])),
            transform,
            visible: true,
            orientation,
            double_sided,
            display_color: Value::Vec3fArray(Arc::from(vec![Vec3::new(0.0, 0.0, 1.0)])),
            display_color_interpolation: t.constant,
            ..GeometryState::default()
        };
        let mut scene = ReferenceScene::default();
        scene
            .geometry
            .insert(Path::parse("/Quad").unwrap(), geometry);
        scene
    }

    fn centre(scene: &ReferenceScene) -> [u8; 4] {
        // A camera on +Z looking down -Z at the quad.
        let mut scene = scene.clone();
        scene.states.insert(
            Path::parse("/Cam").unwrap(),
            crate::reference::StateState {
                ty: tokens().camera,
                transform: DMat4::from_translation(DVec3::new(0.0, 0.0, 10.0)),
                parameter: Value::Float(50.0),
                vertical_aperture: Value::Float(24.0),
                network: None,
            },
        );
        let image = render(&scene, Some(&Path::parse("/Cam").unwrap()), 32, 32).unwrap();
        image.pixel(16, 16)
    }

    #[test]
    fn single_sided_faces_are_culled_from_behind_and_double_sided_ones_are_not() {
        let t = tokens();
        let flip = DMat4::from_rotation_y(std::f64::consts::PI);
        let mirror = DMat4::from_scale(DVec3::new(1.0, 1.0, -1.0));
        let seen = |transform, orientation, double_sided| {
            centre(&quad(transform, orientation, double_sided)) != BACKGROUND
        };
        assert!(seen(DMat4::IDENTITY, t.right_handed, false), "its front");
        assert!(!seen(flip, t.right_handed, false), "turned away: culled");
        assert!(
            seen(flip, t.right_handed, true),
            "turned away, double-sided"
        );
        assert!(
            !seen(DMat4::IDENTITY, t.left_handed, false),
            "left-handed: the other side is front"
        );
        assert!(seen(flip, t.left_handed, false), "left-handed, turned away");
        // A mirror in Z leaves the flat quad's points where they are but turns its normal
        // (the inverse transpose of the mirror): its front now faces away, as Storm draws it.
        assert!(!seen(mirror, t.right_handed, false), "mirrored: culled");
        assert!(
            seen(mirror, t.left_handed, false),
            "mirrored and left-handed"
        );
        // The displayColor shows (blue), shaded.
        let [r, g, b, _] = centre(&quad(DMat4::IDENTITY, t.right_handed, false));
        assert!(b > 100 && r < 10 && g < 10, "{r} {g} {b}");
    }
}
