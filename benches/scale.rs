//! The scale run: a generated scene of 1,000,000 meshes under a realistic hierarchy (10 sites
//! of 100 buildings of 1,000 meshes, each a cube sharing its topology and points) through the
//! whole emulated pipeline (legacy delegate, frontend, the standard chain, backend, the
//! reference render delegate): insert, first sync, a root edit (the world moves: every mesh's
//! world transform is dirty, as a legacy delegate marks it) and a leaf edit. Prints each
//! phase's time and the peak resident set; run it under `/usr/bin/time -v` for the whole
//! process's figures:
//!
//! `cargo bench --bench scale` (`-- --prims N` for another size, `--threads N` for the
//! sync's rayon pool).

use std::time::Instant;

use glam::{DMat4, DVec3, Vec3};
use hydra::core::legacy::{MeshTopology, PrimvarDescriptor, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::{Arc, RwLock, read, write};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::testing::ReferencePipeline;

const SITES: usize = 10;
const BUILDINGS: usize = 100;

/// The generated scene: world transforms are the root's times the mesh's place.
struct City {
    root: RwLock<DMat4>,
    topology: MeshTopology,
    points: Value,
}

/// The mesh's place in the city, from its id's index (the last element, `m<k>`).
fn place(id: &Path) -> DVec3 {
    let k: f64 = id
        .name()
        .as_str()
        .trim_start_matches('m')
        .parse()
        .unwrap_or(0.0);
    DVec3::new(
        k % 1000.0,
        (k / 1000.0).floor() % 100.0,
        (k / 100_000.0).floor(),
    )
}

impl SceneDelegate for City {
    fn transform(&self, id: &Path) -> DMat4 {
        *read(&self.root) * DMat4::from_translation(place(id))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        self.topology.clone()
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().points {
            self.points.clone()
        } else {
            Value::Empty
        }
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        PrimvarDescriptor::points_only(interpolation)
    }
}

fn cube() -> (MeshTopology, Value) {
    let topology = MeshTopology {
        face_vertex_counts: Arc::from(vec![4; 6]),
        face_vertex_indices: Arc::from(vec![
            0, 1, 3, 2, 2, 3, 7, 6, 6, 7, 5, 4, 4, 5, 1, 0, 1, 5, 7, 3, 4, 0, 2, 6,
        ]),
        ..MeshTopology::default()
    };
    let points: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    (topology, Value::Vec3fArray(Arc::from(points)))
}

/// `/City/site<s>/building<b>/m<k>`, in building order.
fn ids(prims: usize) -> Vec<Path> {
    let per_building = prims.div_ceil(SITES * BUILDINGS).max(1);
    let city = Path::parse("/City").expect("a path");
    let mut out = Vec::with_capacity(prims);
    'sites: for s in 0..SITES {
        let site = city
            .append_child(Token::new(&format!("site{s}")))
            .expect("a name");
        for b in 0..BUILDINGS {
            let building = site
                .append_child(Token::new(&format!("building{b}")))
                .expect("a name");
            for _ in 0..per_building {
                if out.len() == prims {
                    break 'sites;
                }
                let mesh = building
                    .append_child(Token::new(&format!("m{}", out.len())))
                    .expect("a name");
                out.push(mesh);
            }
        }
    }
    out
}

fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn arg(name: &str) -> Option<usize> {
    let args: Vec<String> = std::env::args().collect();
    let at = args.iter().position(|a| a == name)?;
    args.get(at + 1)?.parse().ok()
}

fn main() {
    let prims = arg("--prims").unwrap_or(1_000_000);
    let threads = arg("--threads").unwrap_or(2);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool");
    let start = Instant::now();
    let ids = ids(prims);
    let generate = start.elapsed();
    let (topology, points) = cube();
    let city = Arc::new(City {
        root: RwLock::new(DMat4::IDENTITY),
        topology,
        points,
    });
    let delegate: Arc<dyn SceneDelegate> = city.clone();
    let pipeline = ReferencePipeline::new();
    let start = Instant::now();
    pipeline.front().begin_batch();
    for id in &ids {
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
            .expect("distinct ids");
    }
    pipeline.front().end_batch();
    let insert = start.elapsed();
    let start = Instant::now();
    let first = pool.install(|| pipeline.sync());
    let first_sync = start.elapsed();
    assert_eq!(first.rprims, prims);
    let start = Instant::now();
    *write(&city.root) = DMat4::from_translation(DVec3::new(0.0, 10.0, 0.0));
    pipeline
        .front()
        .mark_all_rprims_dirty(RprimDirtyBits::TRANSFORM)
        .expect("every mesh is an rprim");
    let root = pool.install(|| pipeline.sync());
    let root_edit = start.elapsed();
    assert_eq!(root.rprims, prims);
    let leaf = &ids[prims / 2];
    let start = Instant::now();
    pipeline
        .front()
        .mark_rprim_dirty(leaf, RprimDirtyBits::POINTS)
        .expect("a mesh");
    let leaf_stats = pool.install(|| pipeline.sync());
    let leaf_edit = start.elapsed();
    assert_eq!(leaf_stats.rprims, 1);
    let scene = pipeline.reference.snapshot();
    assert_eq!(scene.geometry.len(), prims);
    assert_eq!(
        scene.geometry[leaf].transform.w_axis.y,
        10.0 + place(leaf).y
    );
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "{prims} meshes under {SITES} sites x {BUILDINGS} buildings, the standard chain, {threads} sync threads"
    );
    println!("  generate ids   {:>10.1} ms", ms(generate));
    println!(
        "  insert         {:>10.1} ms  {:>7.0} ns/prim",
        ms(insert),
        insert.as_nanos() as f64 / prims as f64
    );
    println!(
        "  first sync     {:>10.1} ms  {:>7.0} ns/prim",
        ms(first_sync),
        first_sync.as_nanos() as f64 / prims as f64
    );
    println!(
        "  insert + first sync {:>5.2} s",
        (insert + first_sync).as_secs_f64()
    );
    println!(
        "  root edit      {:>10.1} ms  {:>7.0} ns/prim (mark all + sync)",
        ms(root_edit),
        root_edit.as_nanos() as f64 / prims as f64
    );
    println!("  leaf edit      {:>10.3} ms", ms(leaf_edit));
    if let Some(peak) = peak_rss_mib() {
        println!(
            "  peak RSS       {peak:>10.0} MiB  {:>7.0} B/prim",
            peak * 1024.0 * 1024.0 / prims as f64
        );
    }
}
