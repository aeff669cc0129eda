//! Readers racing a writer never leave a stale value in the flattening cache: 8 threads read
//! world matrices, visibility and bindings (some through handles kept across edits) while one
//! thread resyncs prims of a small hierarchy with new opinions; once the writer stops, every
//! prim reads what a fresh flattening of the final scene reads. Bounded in time (rounds of a
//! fixed number of edits), deterministic in its edit sequence.

use std::thread;

use glam::{DMat4, DVec3};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::path::Path;
use hydra::core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle};
use hydra::core::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, VisibilitySchema, XformSchema,
};
use hydra::core::sync::{Arc, AtomicBool, Ordering};
use hydra::core::tokens::tokens;

const PATHS: [&str; 7] = [
    "/R", "/R/A", "/R/A/B", "/R/A/B/C", "/R/D", "/R/D/E", "/R/A/F",
];

fn opinions(seed: u64) -> ContainerHandle {
    let t = tokens();
    let x = (seed % 97) as f64;
    let visible = !seed.is_multiple_of(3);
    let target = Path::parse(&format!("/M{}", seed % 5)).unwrap();
    RetainedContainer::handle([
        (
            t.xform,
            DataSource::Container(
                XformSchema::builder()
                    .matrix(DMat4::from_translation(DVec3::new(x, 0.0, 0.0)))
                    .build(),
            ),
        ),
        (
            t.visibility,
            DataSource::Container(VisibilitySchema::builder().visibility(visible).build()),
        ),
        (
            t.material_bindings,
            DataSource::Container(
                MaterialBindingsSchema::builder()
                    .binding(
                        t.empty,
                        MaterialBindingSchema::builder().path(target).build(),
                    )
                    .build(),
            ),
        ),
    ])
}

/// What a consumer reads of a prim: world x, visibility, bound material.
fn read(data: &ContainerHandle) -> (f64, bool, Option<Path>) {
    let x = XformSchema::from_prim(data)
        .and_then(|s| s.matrix())
        .and_then(|m| m.value(0.0).ok())
        .map_or(f64::NAN, |m| m.w_axis.x);
    let visible = VisibilitySchema::from_prim(data)
        .and_then(|s| s.visibility())
        .and_then(|v| v.value(0.0).ok())
        .unwrap_or(true);
    let bound = MaterialBindingsSchema::from_prim(data)
        .and_then(|s| s.resolved_binding(tokens().empty))
        .and_then(|b| b.path()?.value(0.0).ok());
    (x, visible, bound)
}

fn next(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

#[test]
fn readers_racing_a_writer_leave_no_stale_value() {
    let paths: Vec<Path> = PATHS.iter().map(|p| Path::parse(p).unwrap()).collect();
    for round in 0..6u64 {
        let input = RetainedSceneIndex::new();
        input.add_prims(
            paths
                .iter()
                .enumerate()
                .map(|(i, p)| PrimEntry::new(p.clone(), tokens().xform, Some(opinions(i as u64))))
                .collect(),
        );
        let handle: SceneIndexHandle = input.clone();
        let flat = FlatteningSceneIndex::new(handle.clone());
        let done = Arc::new(AtomicBool::new(false));
        thread::scope(|scope| {
            for reader in 0..8u64 {
                let (flat, done, paths) = (&flat, done.clone(), &paths);
                scope.spawn(move || {
                    let mut state = 0x9e37_79b9 ^ ((reader + 1) * (round + 7));
                    let mut kept: Vec<ContainerHandle> = Vec::new();
                    while !done.load(Ordering::Acquire) {
                        let path = &paths[next(&mut state) as usize % paths.len()];
                        let data = flat.prim(path).data.unwrap();
                        if next(&mut state).is_multiple_of(4) {
                            kept.push(data);
                        } else {
                            read(&data);
                        }
                        if kept.len() > 3 {
                            // Late reads through handles got before later edits.
                            for old in kept.drain(..) {
                                read(&old);
                            }
                        }
                    }
                });
            }
            let mut state = 0x2545_f491 + round;
            for _ in 0..3_000 {
                let path = paths[next(&mut state) as usize % paths.len()].clone();
                input.add_prims(vec![PrimEntry::new(
                    path,
                    tokens().xform,
                    Some(opinions(next(&mut state))),
                )]);
            }
            done.store(true, Ordering::Release);
        });
        let fresh = FlatteningSceneIndex::new(handle);
        for path in &paths {
            assert_eq!(
                read(&flat.prim(path).data.unwrap()),
                read(&fresh.prim(path).data.unwrap()),
                "{path} is stale after round {round}"
            );
        }
    }
}
