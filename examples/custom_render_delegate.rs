//! A renderer of its own, mesh-only, driven through the pipeline builder: it names the one
//! rprim type it draws and creates its rprims; the defaults of `RenderDelegate` cover sprims
//! and bprims. The same legacy scene is synced with scene index emulation on and off (the
//! emulation switch), and the renderer ends with the same triangles either way.
//! Run: `cargo run --example custom_render_delegate`.

use std::collections::BTreeMap;

use hydra::core::sync::{Mutex, lock};
use hydra::prelude::*;

/// What the renderer keeps per mesh: its triangle count and world-space x of its first point.
type Drawn = Arc<Mutex<BTreeMap<Path, (usize, f32)>>>;

/// The renderer: draws meshes, nothing else.
#[derive(Clone, Default)]
struct Triangles {
    drawn: Drawn,
}

struct TriangleMesh {
    drawn: Drawn,
    triangles: usize,
    first_x: f32,
    world: DMat4,
}

impl Rprim for TriangleMesh {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        if bits.intersects(RprimDirtyBits::TOPOLOGY) {
            let topology = delegate.mesh_topology(id);
            // A fan of (n - 2) triangles per face.
            self.triangles = topology
                .face_vertex_counts
                .iter()
                .map(|&n| n.max(2) as usize - 2)
                .sum();
        }
        if bits.intersects(RprimDirtyBits::TRANSFORM) {
            self.world = delegate.transform(id);
        }
        if bits.intersects(RprimDirtyBits::POINTS)
            && let Value::Vec3fArray(points) = delegate.get(id, tokens().points)
        {
            let first = points.first().copied().unwrap_or(Vec3::ZERO);
            self.first_x = self.world.transform_point3(first.as_dvec3()).x as f32;
        }
        lock(&self.drawn).insert(id.clone(), (self.triangles, self.first_x));
    }
}

impl RenderDelegate for Triangles {
    fn supported_rprim_types(&self) -> Vec<Token> {
        vec![tokens().mesh]
    }

    fn create_rprim(&self, _ty: Token, _id: &Path) -> Box<dyn Rprim> {
        Box::new(TriangleMesh {
            drawn: self.drawn.clone(),
            triangles: 0,
            first_x: 0.0,
            world: DMat4::IDENTITY,
        })
    }
}

/// A legacy scene: a row of meshes with 1 to 4 quads each, and a camera the renderer ignores.
struct Row;

impl SceneDelegate for Row {
    fn transform(&self, id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(index(id) as f64 * 10.0, 0.0, 0.0))
    }
    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        let quads = index(id) + 1;
        MeshTopology {
            face_vertex_counts: Arc::from(vec![4; quads]),
            face_vertex_indices: Arc::from(
                (0..4 * quads as i32).map(|i| i % 4).collect::<Vec<_>>(),
            ),
            ..MeshTopology::default()
        }
    }
    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().points {
            Value::from(vec![Vec3::new(1.0, 0.0, 0.0); 4])
        } else {
            Value::Empty
        }
    }
    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        if interpolation != t.vertex {
            return Vec::new();
        }
        vec![PrimvarDescriptor::points()]
    }
}

fn index(id: &Path) -> usize {
    id.name()
        .as_str()
        .trim_start_matches('M')
        .parse()
        .unwrap_or(0)
}

fn render(emulation: bool) -> BTreeMap<Path, (usize, f32)> {
    let renderer = Triangles::default();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(renderer.clone()))
        .emulation(emulation)
        .build();
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Row);
    for i in 0..4 {
        let id = Path::parse(&format!("/Row/M{i}")).expect("path");
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), id)
            .expect("new id");
    }
    pipeline
        .front()
        .insert_sprim(
            tokens().camera,
            delegate,
            Path::parse("/Camera").expect("path"),
        )
        .expect("new id");
    let stats = pipeline.sync();
    assert_eq!(
        (stats.rprims, stats.sprims),
        (4, 0),
        "the camera is not the renderer's"
    );
    lock(&renderer.drawn).clone()
}

fn main() {
    let emulated = render(true);
    let direct = render(false);
    assert_eq!(
        emulated, direct,
        "the emulation switch changes nothing the renderer sees"
    );
    for (id, (triangles, x)) in &emulated {
        assert_eq!(*triangles, 2 * (index(id) + 1));
        assert_eq!(*x, 1.0 + 10.0 * index(id) as f32);
        println!("{id}: {triangles} triangles, first point at x = {x}");
    }
}

#[test]
fn example_runs() {
    main();
}
