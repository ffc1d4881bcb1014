//! Chained setters for the settings structs, which are `#[non_exhaustive]`
//! (a field added later breaks no caller): outside the crate they are
//! built as `Settings::default().field(value).other(value)`, each method
//! named for the field it sets.

/// `setters!(impl[T: Real] SteadyCriterion<T> { tolerance: T, max_time: T })`
/// writes one `fn tolerance(self, value: T) -> Self` per field.
macro_rules! setters {
    (impl[$($generics:tt)*] $ty:ty { $($field:ident: $fty:ty),* $(,)? }) => {
        impl<$($generics)*> $ty {
            $(
                #[doc = concat!("The same settings with `", stringify!($field), "` set to `value` (see the field).")]
                #[must_use]
                pub fn $field(mut self, value: $fty) -> Self {
                    self.$field = value;
                    self
                }
            )*
        }
    };
}

pub(crate) use setters;
