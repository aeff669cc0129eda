//! Cost per prim against depth: 100k legacy meshes through the whole mixed pipeline
//! (frontend, merging, flattening, dependency forwarding, backend) as chains 1k, 10k and 100k
//! deep, beside a flat scene of the same 100k. Holding the prim count fixed separates what
//! depth costs from what size costs (caches outgrown). Each per-prim operation is O(1) or
//! O(log n) whatever the depth, so the per-prim costs across depths stay within 2x.
//! Run: `cargo bench --bench depth` (`-- --quick` for one repeat).

use std::time::{Duration, Instant};

use glam::{DMat4, DVec3};
use hydra::core::legacy::{MeshTopology, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::testing::ReferencePipeline;

struct Meshes {
    topology: MeshTopology,
}

impl SceneDelegate for Meshes {
    fn transform(&self, id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(id.element_count() as f64, 0.0, 0.0))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        self.topology.clone()
    }
}

/// `count` prim paths as chains `depth` deep, side by side under `/`, each prim the child of
/// the previous one of its chain; `depth` 1 is a flat scene (every prim a child of `/Flat`).
fn forest(count: usize, depth: usize) -> Vec<Path> {
    let name = Token::new("m");
    let flat = Path::parse("/Flat").expect("path");
    let mut out = Vec::with_capacity(count);
    let mut parent = Path::root();
    for i in 0..count {
        let path = if depth == 1 {
            flat.append_child(Token::new(&format!("m{i}")))
                .expect("name")
        } else {
            if i % depth == 0 {
                parent = Path::root()
                    .append_child(Token::new(&format!("c{}", i / depth)))
                    .expect("name");
            }
            parent.append_child(name).expect("name")
        };
        if depth > 1 {
            parent = path.clone();
        }
        out.push(path);
    }
    out
}

struct Times {
    insert: Duration,
    sync: Duration,
    leaf_edit: Duration,
}

fn run(paths: &[Path]) -> Times {
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Meshes {
        topology: MeshTopology {
            face_vertex_counts: Arc::from(vec![3]),
            face_vertex_indices: Arc::from(vec![0, 1, 2]),
            ..MeshTopology::default()
        },
    });
    let pipeline = ReferencePipeline::new();
    let start = Instant::now();
    pipeline.front().begin_batch();
    for path in paths {
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), path.clone())
            .expect("new id");
    }
    pipeline.front().end_batch();
    let insert = start.elapsed();
    let start = Instant::now();
    let stats = pipeline.sync();
    let sync = start.elapsed();
    assert_eq!(stats.rprims, paths.len());
    let leaf = paths.last().expect("prims");
    let start = Instant::now();
    for _ in 0..100 {
        pipeline
            .front()
            .mark_rprim_dirty(leaf, RprimDirtyBits::TRANSFORM)
            .expect("inserted");
        pipeline.sync();
    }
    let leaf_edit = start.elapsed() / 100;
    Times {
        insert,
        sync,
        leaf_edit,
    }
}

fn best(paths: &[Path], repeats: usize) -> Times {
    let mut out = run(paths);
    for _ in 1..repeats {
        let next = run(paths);
        out.insert = out.insert.min(next.insert);
        out.sync = out.sync.min(next.sync);
        out.leaf_edit = out.leaf_edit.min(next.leaf_edit);
    }
    out
}

fn per_prim(time: Duration, count: usize) -> f64 {
    time.as_nanos() as f64 / count as f64
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let repeats = if quick { 1 } else { 3 };
    println!(
        "legacy meshes through the mixed pipeline, best of {repeats}, ns per prim (leaf edit: ns per edit + sync)"
    );
    println!(
        "{:>8} {:>8} {:>10} {:>10} {:>12}",
        "prims", "depth", "insert", "sync", "leaf edit"
    );
    let row = |count: usize, depth: usize| {
        let times = best(&forest(count, depth), repeats);
        let (insert, sync) = (per_prim(times.insert, count), per_prim(times.sync, count));
        println!(
            "{count:>8} {depth:>8} {insert:>10.0} {sync:>10.0} {:>12.0}",
            times.leaf_edit.as_nanos() as f64
        );
        (insert, sync)
    };
    // Depth alone: the same 100k prims as one flat scene, as 100 chains 1k deep, 10 chains 10k
    // deep and one chain 100k deep.
    const N: usize = 100_000;
    let flat = row(N, 1);
    let depths: Vec<(f64, f64)> = [1_000, 10_000, 100_000]
        .into_iter()
        .map(|depth| row(N, depth))
        .collect();
    let spread = |pick: fn(&(f64, f64)) -> f64| {
        let values: Vec<f64> = depths.iter().map(pick).collect();
        let max = values.iter().copied().fold(f64::MIN, f64::max);
        let min = values.iter().copied().fold(f64::MAX, f64::min);
        max / min
    };
    println!(
        "{N} prims at depth 1k, 10k, 100k, largest over smallest per prim: insert {:.2}, first sync {:.2}   (bar: at most 2)",
        spread(|t| t.0),
        spread(|t| t.1)
    );
    let deepest = depths[depths.len() - 1];
    println!(
        "one chain 100k deep over a flat scene of {N}: insert {:.2}, first sync {:.2}",
        deepest.0 / flat.0,
        deepest.1 / flat.1
    );
    // Size and depth together, for scale: a chain as deep as the scene is large.
    let small = row(1_000, 1_000);
    println!(
        "one chain 100k deep over one chain 1k deep, per prim: insert {:.2}, first sync {:.2}   (size and depth grow together; a flat scene's cost grows with size too)",
        deepest.0 / small.0,
        deepest.1 / small.1
    );
}
