//! A small rasterizer over what the reference render delegate holds, so a user can see a
//! synced scene: every visible mesh (implicit surfaces arrive tessellated) is drawn with a
//! z-buffer in perspective, from a camera the scene synced or from a framing one, flat-shaded
//! in a colour per bound material (per prim when unbound). Faces are drawn from both sides.
//!
//! Limits: no clipping against the near plane (a triangle with a vertex behind it is
//! skipped), no textures, no lights of the scene (a headlight shades).

use glam::{DMat4, DVec3, Vec3};
use hydra_core::path::Path;
use hydra_core::value::Value;

use crate::reference::ReferenceScene;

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

/// A visible mesh's triangles in world space, with its colour.
fn triangles(scene: &ReferenceScene) -> Vec<([DVec3; 3], Vec3)> {
    let mut out = Vec::new();
    for (id, geometry) in &scene.geometry {
        let Value::Vec3fArray(points) = &geometry.points else {
            continue;
        };
        if !geometry.visible {
            continue;
        }
        let colour = palette(geometry.material.as_ref().unwrap_or(id));
        let world: Vec<DVec3> = points
            .iter()
            .map(|p| geometry.transform.transform_point3(p.as_dvec3()))
            .collect();
        let mut start = 0usize;
        for &count in &geometry.counts {
            let count = count.max(0) as usize;
            let face = geometry.indices.get(start..start + count);
            start += count;
            let Some(face) = face else {
                break;
            };
            let corner = |k: usize| world.get(face[k] as usize).copied();
            for k in 1..count.saturating_sub(1) {
                if let (Some(a), Some(b), Some(c)) = (corner(0), corner(k), corner(k + 1)) {
                    out.push(([a, b, c], colour));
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
            // A 24 mm vertical aperture (USD's default is 15.29; 24 frames more).
            (state.transform, 2.0 * (12.0 / focal).atan())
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
    for (corners, colour) in &triangles {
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
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        let toward = (eye - corners[0]).normalize_or_zero();
        let light = normal.normalize_or_zero().dot(toward).abs() as f32;
        let shade = *colour * (0.25 + 0.75 * light);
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
fn framing(triangles: &[([DVec3; 3], Vec3)], fov: f64, aspect: f64) -> DMat4 {
    let points = triangles
        .iter()
        .flat_map(|(t, _)| t.iter())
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
