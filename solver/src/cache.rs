//! A value found once from data that does not change, kept beside that data and taking no
//! part in its comparisons (a cache is not part of a model's identity).

/// A lazily filled cache: equal to every other, skipped by serde (its owner marks the field
/// `#[serde(skip)]`), cloned with its contents.
#[derive(Debug, Clone, Default)]
pub(crate) struct Cache<T>(std::sync::OnceLock<T>);

impl<T> Cache<T> {
    /// The cached value, computed by `init` on first use.
    pub(crate) fn get_or_init(&self, init: impl FnOnce() -> T) -> &T {
        self.0.get_or_init(init)
    }
}

impl<T> PartialEq for Cache<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
