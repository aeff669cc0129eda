//! A container built on first use.

use super::{ContainerDataSource, ContainerHandle, DataSource, Names};
use crate::sync::{Arc, Mutex, OnceLock, lock};
use crate::token::Token;

type Build = Box<dyn FnOnce() -> ContainerHandle + Send>;

/// Forwards to the container its closure returns; the closure runs once, on the first call to
/// `names` or `get`, from whichever thread gets there first (the others wait for it).
///
/// The closure must not read this same container (that would wait on itself).
pub struct LazyContainer {
    build: Mutex<Option<Build>>,
    built: OnceLock<ContainerHandle>,
}

impl LazyContainer {
    /// A lazy container running `build` once when first read.
    pub fn new(build: impl FnOnce() -> ContainerHandle + Send + 'static) -> LazyContainer {
        LazyContainer {
            build: Mutex::new(Some(Box::new(build))),
            built: OnceLock::new(),
        }
    }

    /// The same, as a shared handle.
    pub fn handle(build: impl FnOnce() -> ContainerHandle + Send + 'static) -> ContainerHandle {
        Arc::new(LazyContainer::new(build))
    }

    /// True once the closure has run.
    pub fn is_built(&self) -> bool {
        self.built.get().is_some()
    }

    fn container(&self) -> &ContainerHandle {
        self.built.get_or_init(|| {
            let build = lock(&self.build).take();
            match build {
                Some(build) => build(),
                // Only reachable if an earlier build panicked; an empty container is the
                // honest answer then.
                None => super::retained::RetainedContainer::empty(),
            }
        })
    }
}

impl ContainerDataSource for LazyContainer {
    fn names(&self) -> Names {
        self.container().names()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        self.container().get(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::retained::{RetainedContainer, RetainedSampled};
    use crate::sync::AtomicU64;
    use crate::sync::Ordering::SeqCst;

    #[test]
    fn builds_once_on_first_use_even_under_contention() {
        let calls = Arc::new(AtomicU64::new(0));
        let counter = calls.clone();
        let lazy = Arc::new(LazyContainer::new(move || {
            counter.fetch_add(1, SeqCst);
            RetainedContainer::handle([(Token::new("x"), RetainedSampled::data_source(1))])
        }));
        assert!(!lazy.is_built());
        assert_eq!(calls.load(SeqCst), 0);
        std::thread::scope(|scope| {
            for _ in 0..8 {
                let lazy = lazy.clone();
                scope.spawn(move || {
                    assert!(lazy.get(Token::new("x")).is_some());
                    assert_eq!(lazy.names().len(), 1);
                });
            }
        });
        assert!(lazy.is_built());
        assert_eq!(calls.load(SeqCst), 1);
    }
}
