//! Implicit-surface tessellation: `cube`, `sphere`, `cylinder`, `cone` and `capsule` prims
//! become meshes, for renderers that draw only meshes (they add it through the
//! [`registry`](super::registry)).
//!
//! A shape prim is served with type `mesh`; its data gains `mesh` (topology, subdivision scheme
//! `none`, single-sided) and `primvars/points` (vertex interpolation, role `point`) computed from
//! the shape's parameters when first read, laid over its own data (its own primvars stay). The
//! parameters are read from a container named like the shape, with USD's fallbacks:
//!
//! | shape | parameters (default) | tessellation |
//! |---|---|---|
//! | `cube` | `size` (2) | 8 points, 6 quads |
//! | `sphere` | `radius` (1) | 10 slices × 6 stacks: 52 points, 60 faces |
//! | `cylinder` | `height` (2), `radius` (1), `axis` (`Z`) | 10 slices, capped: 22 points, 30 faces |
//! | `cone` | `height` (2), `radius` (1), `axis` (`Z`) | 10 slices, capped: 12 points, 20 faces |
//! | `capsule` | `height` (1), `radius` (0.5), `axis` (`Z`) | two hemispheres of 3 stacks and the cylinder between: 62 points, 70 faces |
//!
//! Dirtying follows the parameters: a Dirtied entry under `<shape>` also dirties
//! `primvars/points` (the topology never changes); Added entries carry the type `mesh`.
//! Batches that touch no shape parameter pass through unchanged.

use glam::{DVec3, Vec3};

use crate::data_source::lazy::LazyContainer;
use crate::data_source::overlay::OverlayContainer;
use crate::data_source::retained::RetainedContainer;
use crate::data_source::{ContainerHandle, DataSource, Names, locate};
use crate::locator::Locator;
use crate::path::Path;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{AddedEntry, DirtiedEntry, RemovedEntry};
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::schema::{MeshSchema, MeshTopologySchema, PrimvarSchema, PrimvarsSchema};
use crate::sync::Arc;
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::Value;

const SLICES: usize = 10;

fn is_shape(ty: Token) -> bool {
    let t = tokens();
    [t.cube, t.sphere, t.cylinder, t.cone, t.capsule].contains(&ty)
}

/// A generated mesh: points and faces.
struct Tessellation {
    points: Vec<Vec3>,
    counts: Vec<i32>,
    indices: Vec<i32>,
}

/// A surface of revolution about +Z: optional poles and rings of `(radius, z)`, bottom to top.
fn lathe(bottom_pole: Option<f64>, rings: &[(f64, f64)], top_pole: Option<f64>) -> Tessellation {
    let mut points = Vec::new();
    let mut counts = Vec::new();
    let mut indices = Vec::new();
    for &(radius, z) in rings {
        for j in 0..SLICES {
            let angle = std::f64::consts::TAU * j as f64 / SLICES as f64;
            points.push(DVec3::new(radius * angle.cos(), radius * angle.sin(), z));
        }
    }
    let ring = |i: usize, j: usize| (i * SLICES + j % SLICES) as i32;
    for i in 0..rings.len().saturating_sub(1) {
        for j in 0..SLICES {
            counts.push(4);
            indices.extend([
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            ]);
        }
    }
    if let Some(z) = bottom_pole {
        let pole = points.len() as i32;
        points.push(DVec3::new(0.0, 0.0, z));
        for j in 0..SLICES {
            counts.push(3);
            indices.extend([pole, ring(0, j + 1), ring(0, j)]);
        }
    }
    if let Some(z) = top_pole {
        let pole = points.len() as i32;
        points.push(DVec3::new(0.0, 0.0, z));
        let last = rings.len() - 1;
        for j in 0..SLICES {
            counts.push(3);
            indices.extend([pole, ring(last, j), ring(last, j + 1)]);
        }
    }
    Tessellation {
        points: points.into_iter().map(|p| p.as_vec3()).collect(),
        counts,
        indices,
    }
}

/// Rings of a hemisphere of `radius` centred at `z`, `stacks` of them, excluding the pole.
fn hemisphere_rings(radius: f64, z: f64, stacks: usize, upper: bool) -> Vec<(f64, f64)> {
    (0..stacks)
        .map(|k| {
            // k = 0 is the equator; the pole itself is added by the lathe.
            let angle = std::f64::consts::FRAC_PI_2 * k as f64 / stacks as f64;
            let (r, h) = (radius * angle.cos(), radius * angle.sin());
            (r, if upper { z + h } else { z - h })
        })
        .collect()
}

fn parameter(data: Option<&ContainerHandle>, shape: Token, name: Token, default: f64) -> f64 {
    let Some(data) = data else { return default };
    let Some(found) = locate(data, &Locator::new(&[shape, name])) else {
        return default;
    };
    match found.as_sampled().map(|s| s.value(0.0)) {
        Some(Value::Double(v)) => v,
        Some(Value::Float(v)) => f64::from(v),
        _ => default,
    }
}

fn axis(data: Option<&ContainerHandle>, shape: Token) -> Token {
    data.and_then(|d| locate(d, &Locator::new(&[shape, tokens().axis])))
        .and_then(|found| found.as_sampled()?.value(0.0).get::<Token>())
        .unwrap_or(tokens().z)
}

fn tessellate(shape: Token, data: Option<&ContainerHandle>) -> Tessellation {
    let t = tokens();
    let mut mesh = if shape == t.cube {
        let half = parameter(data, shape, t.size, 2.0) / 2.0;
        let points = (0..8)
            .map(|i| {
                let corner = |bit: usize| if i & bit != 0 { half } else { -half };
                DVec3::new(corner(1), corner(2), corner(4)).as_vec3()
            })
            .collect();
        let indices = vec![
            0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5,
        ];
        Tessellation {
            points,
            counts: vec![4; 6],
            indices,
        }
    } else if shape == t.sphere {
        let radius = parameter(data, shape, t.radius, 1.0);
        let stacks = 6;
        let rings: Vec<(f64, f64)> = (1..stacks)
            .map(|k| {
                let polar = std::f64::consts::PI * k as f64 / stacks as f64;
                (radius * polar.sin(), -radius * polar.cos())
            })
            .collect();
        lathe(Some(-radius), &rings, Some(radius))
    } else if shape == t.cylinder {
        let (height, radius) = (
            parameter(data, shape, t.height, 2.0),
            parameter(data, shape, t.radius, 1.0),
        );
        lathe(
            Some(-height / 2.0),
            &[(radius, -height / 2.0), (radius, height / 2.0)],
            Some(height / 2.0),
        )
    } else if shape == t.cone {
        let (height, radius) = (
            parameter(data, shape, t.height, 2.0),
            parameter(data, shape, t.radius, 1.0),
        );
        lathe(
            Some(-height / 2.0),
            &[(radius, -height / 2.0)],
            Some(height / 2.0),
        )
    } else {
        let (height, radius) = (
            parameter(data, shape, t.height, 1.0),
            parameter(data, shape, t.radius, 0.5),
        );
        let mut rings = hemisphere_rings(radius, -height / 2.0, 3, false);
        rings.reverse();
        rings.extend(hemisphere_rings(radius, height / 2.0, 3, true));
        lathe(
            Some(-height / 2.0 - radius),
            &rings,
            Some(height / 2.0 + radius),
        )
    };
    let axis = axis(data, shape);
    for point in &mut mesh.points {
        // Cyclic permutations keep the winding.
        *point = if axis == t.x {
            Vec3::new(point.z, point.x, point.y)
        } else if axis == t.y {
            Vec3::new(point.y, point.z, point.x)
        } else {
            *point
        };
    }
    mesh
}

fn generated(shape: Token, data: Option<ContainerHandle>) -> ContainerHandle {
    LazyContainer::handle(move || {
        let mesh = tessellate(shape, data.as_ref());
        let t = tokens();
        let topology = MeshTopologySchema::builder()
            .face_vertex_counts(Arc::<[i32]>::from(mesh.counts))
            .face_vertex_indices(Arc::<[i32]>::from(mesh.indices))
            .orientation(t.right_handed)
            .build();
        let mesh_container = MeshSchema::builder()
            .topology(topology)
            .subdivision_scheme(t.none)
            .double_sided(false)
            .build();
        let points = PrimvarSchema::builder()
            .primvar_value(Arc::<[Vec3]>::from(mesh.points))
            .interpolation(t.vertex)
            .role(t.point)
            .build();
        let primvars = PrimvarsSchema::builder().primvar(t.points, points).build();
        RetainedContainer::handle([
            (t.mesh, DataSource::Container(mesh_container)),
            (t.primvars, DataSource::Container(primvars)),
        ])
    })
}

/// Turns implicit surfaces into meshes; see the module docs.
pub struct ImplicitSurfaceSceneIndex {
    input: FilterInput,
    sender: NoticeSender,
}

impl ImplicitSurfaceSceneIndex {
    /// Tessellates the shapes of `input`.
    pub fn new(input: SceneIndexHandle) -> Arc<ImplicitSurfaceSceneIndex> {
        Arc::new_cyclic(|me| ImplicitSurfaceSceneIndex {
            input: FilterInput::new(input, me.clone()),
            sender: NoticeSender::new(),
        })
    }
}

impl SceneIndex for ImplicitSurfaceSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        let prim = self.input.scene().prim(path);
        if !is_shape(prim.ty) {
            return prim;
        }
        let generated = generated(prim.ty, prim.data.clone());
        let data = match prim.data {
            Some(own) => OverlayContainer::handle([generated, own]),
            None => generated,
        };
        Prim {
            ty: tokens().mesh,
            data: Some(data),
        }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        self.input.scene().child_prim_names(path)
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

fn shape_locators() -> [Locator; 5] {
    let t = tokens();
    [t.cube, t.sphere, t.cylinder, t.cone, t.capsule].map(Locator::from_token)
}

impl SceneIndexObserver for ImplicitSurfaceSceneIndex {
    fn prims_added(&self, _input: &dyn SceneIndex, entries: &[AddedEntry]) {
        if !entries.iter().any(|e| is_shape(e.ty)) {
            return self.sender.send_added(self, entries);
        }
        let out: Vec<AddedEntry> = entries
            .iter()
            .map(|e| AddedEntry {
                path: e.path.clone(),
                ty: if is_shape(e.ty) { tokens().mesh } else { e.ty },
            })
            .collect();
        self.sender.send_added(self, &out);
    }

    fn prims_removed(&self, _input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        self.sender.send_removed(self, entries);
    }

    fn prims_dirtied(&self, input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let shapes = shape_locators();
        let touches = |e: &DirtiedEntry| {
            shapes.iter().any(|s| e.locators.intersects(s)) && is_shape(input.prim(&e.path).ty)
        };
        if !entries.iter().any(touches) {
            return self.sender.send_dirtied(self, entries);
        }
        let points = Locator::new(&[tokens().primvars, tokens().points]);
        let out: Vec<DirtiedEntry> = entries
            .iter()
            .map(|e| {
                let mut locators = e.locators.clone();
                if touches(e) {
                    locators.insert(points.clone());
                }
                DirtiedEntry {
                    path: e.path.clone(),
                    locators,
                }
            })
            .collect();
        self.sender.send_dirtied(self, &out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::retained::RetainedSampled;
    use crate::scene_index::recording::RecordingObserver;
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};
    use crate::testing::p;

    fn shape_data(shape: Token, params: &[(Token, Value)]) -> Option<ContainerHandle> {
        let inner = RetainedContainer::handle(
            params
                .iter()
                .map(|(n, v)| (*n, RetainedSampled::data_source(v.clone()))),
        );
        Some(RetainedContainer::handle([(
            shape,
            DataSource::Container(inner),
        )]))
    }

    fn mesh_of(scene: &dyn SceneIndex, path: &str) -> (Vec<Vec3>, Vec<i32>, Vec<i32>) {
        let prim = scene.prim(&p(path));
        assert_eq!(prim.ty, tokens().mesh);
        let data = prim.data.unwrap();
        let topology = MeshTopologySchema::from_prim(&data).unwrap();
        let counts = topology
            .face_vertex_counts()
            .unwrap()
            .value(0.0)
            .unwrap()
            .to_vec();
        let indices = topology
            .face_vertex_indices()
            .unwrap()
            .value(0.0)
            .unwrap()
            .to_vec();
        let points = PrimvarsSchema::from_prim(&data)
            .unwrap()
            .primvar(tokens().points)
            .unwrap()
            .value()
            .unwrap()
            .value(0.0);
        let points: Arc<[Vec3]> = points.get().unwrap();
        (points.to_vec(), counts, indices)
    }

    #[test]
    fn every_shape_gives_a_valid_closed_mesh() {
        let t = tokens();
        let input = RetainedSceneIndex::new();
        input.add_prims(vec![
            PrimEntry::new(
                p("/Cube"),
                t.cube,
                shape_data(t.cube, &[(t.size, Value::Double(4.0))]),
            ),
            PrimEntry::new(p("/Sphere"), t.sphere, None),
            PrimEntry::new(
                p("/Cylinder"),
                t.cylinder,
                shape_data(t.cylinder, &[(t.axis, Value::Token(t.x))]),
            ),
            PrimEntry::new(p("/Cone"), t.cone, None),
            PrimEntry::new(p("/Capsule"), t.capsule, None),
            PrimEntry::new(p("/Mesh"), t.mesh, None),
        ]);
        let handle: SceneIndexHandle = input.clone();
        let scene = ImplicitSurfaceSceneIndex::new(handle);
        for (path, points, faces) in [
            ("/Cube", 8, 6),
            ("/Sphere", 52, 60),
            ("/Cylinder", 22, 30),
            ("/Cone", 12, 20),
            ("/Capsule", 62, 70),
        ] {
            let (pts, counts, indices) = mesh_of(scene.as_ref(), path);
            assert_eq!((pts.len(), counts.len()), (points, faces), "{path}");
            assert_eq!(counts.iter().sum::<i32>() as usize, indices.len(), "{path}");
            assert!(indices.iter().all(|&i| (i as usize) < pts.len()), "{path}");
            // Closed: every edge is used by exactly two faces, in opposite directions.
            let mut edges = std::collections::HashMap::new();
            let mut start = 0;
            for &count in &counts {
                let face = &indices[start..start + count as usize];
                for k in 0..face.len() {
                    *edges
                        .entry((face[k], face[(k + 1) % face.len()]))
                        .or_insert(0) += 1;
                }
                start += count as usize;
            }
            assert!(
                edges
                    .iter()
                    .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)),
                "{path} is not closed and consistently wound"
            );
        }
        let (cube, _, _) = mesh_of(scene.as_ref(), "/Cube");
        assert!(
            cube.iter().all(|v| v.abs() == Vec3::splat(2.0)),
            "size 4 gives corners at ±2"
        );
        let (cylinder, _, _) = mesh_of(scene.as_ref(), "/Cylinder");
        assert!(
            cylinder.iter().all(|v| v.x.abs() <= 1.0 + 1e-6),
            "axis X puts the height along x"
        );
        assert!(cylinder.iter().any(|v| v.x == 1.0));
        assert_eq!(scene.prim(&p("/Mesh")).ty, tokens().mesh);
    }

    #[test]
    fn notices_follow_the_shape_parameters() {
        let t = tokens();
        let input = RetainedSceneIndex::new();
        let handle: SceneIndexHandle = input.clone();
        let scene = ImplicitSurfaceSceneIndex::new(handle);
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.add_observer(&observer);
        input.add_prims(vec![
            PrimEntry::new(p("/S"), t.sphere, None),
            PrimEntry::new(p("/X"), Token::new("xform"), None),
        ]);
        input
            .dirty_prims(vec![
                DirtiedEntry {
                    path: p("/S"),
                    locators: Locator::parse("sphere/radius").unwrap().into(),
                },
                DirtiedEntry {
                    path: p("/X"),
                    locators: Locator::parse("sphere").unwrap().into(),
                },
            ])
            .unwrap();
        input
            .dirty_prims(vec![DirtiedEntry {
                path: p("/S"),
                locators: Locator::parse("xform").unwrap().into(),
            }])
            .unwrap();
        input.rename_prim(&p("/S"), &p("/T")).unwrap();
        input.remove_prims(vec![p("/T")]).unwrap();
        insta::assert_snapshot!(
            "implicit_surface_scripted_edits",
            recorder.take_transcript()
        );
    }
}
