//! Cost per prim against depth: a chain of legacy meshes 1k, 10k and 100k levels deep through
//! the whole mixed pipeline (frontend, merging, flattening, dependency forwarding, backend),
//! beside a flat scene of the same size. Each per-prim operation is O(1) or O(log n) whatever
//! the depth, so the per-prim cost at 100k stays within 2x of the cost at 1k; the flat scene
//! of each size separates what depth costs from what size costs (caches outgrown).
//! Run: `cargo bench --bench depth` (`-- --quick` for one repeat).

use std::time::{Duration, Instant};

use glam::{DMat4, DVec3};
use hydra::core::legacy::{MeshTopology, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::pipeline::MixedPipeline;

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

/// `count` prim paths, each the child of the previous one (`deep`) or of one shared parent.
fn paths(count: usize, deep: bool) -> Vec<Path> {
    let name = Token::new("m");
    let mut out = Vec::with_capacity(count);
    let mut parent = Path::root();
    for i in 0..count {
        let path = if deep {
            parent.append_child(name).expect("name")
        } else {
            parent
                .append_child(Token::new(&format!("m{i}")))
                .expect("name")
        };
        if deep {
            parent = path.clone();
        } else if i == 0 {
            parent = Path::parse("/Flat").expect("path");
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
    let pipeline = MixedPipeline::new();
    let start = Instant::now();
    pipeline.front.begin_batch();
    for path in paths {
        pipeline
            .front
            .insert_rprim(tokens().mesh, delegate.clone(), path.clone())
            .expect("new id");
    }
    pipeline.front.end_batch();
    let insert = start.elapsed();
    let start = Instant::now();
    let stats = pipeline.sync();
    let sync = start.elapsed();
    assert_eq!(stats.rprims, paths.len());
    let leaf = paths.last().expect("prims");
    let start = Instant::now();
    for _ in 0..100 {
        pipeline
            .front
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
        "{:>8} {:>6} {:>10} {:>10} {:>12}",
        "prims", "shape", "insert", "sync", "leaf edit"
    );
    let mut deep = Vec::new();
    let mut flat = Vec::new();
    for count in [1_000, 10_000, 100_000] {
        for is_deep in [false, true] {
            let times = best(&paths(count, is_deep), repeats);
            let (insert, sync) = (per_prim(times.insert, count), per_prim(times.sync, count));
            println!(
                "{count:>8} {:>6} {insert:>10.0} {sync:>10.0} {:>12.0}",
                if is_deep { "chain" } else { "flat" },
                times.leaf_edit.as_nanos() as f64
            );
            if is_deep {
                deep.push((insert, sync));
            } else {
                flat.push((insert, sync));
            }
        }
    }
    for (i, count) in [1_000, 10_000, 100_000].into_iter().enumerate() {
        println!(
            "chain over flat at {count}: insert {:.2}, first sync {:.2}   (depth alone)",
            deep[i].0 / flat[i].0,
            deep[i].1 / flat[i].1
        );
    }
    let (first, last) = (deep[0], deep[deep.len() - 1]);
    println!(
        "chain 100k over chain 1k, per prim: insert {:.2}, first sync {:.2}   (bar: at most 2)",
        last.0 / first.0,
        last.1 / first.1
    );
}
