//! The method signatures that a model wrapping another model passes on
//! unchanged ([`crate::physics::any_model::AnyModel`] to the held model,
//! [`crate::physics::loss::WithLoss`] to its model without the loss), listed
//! once. Each list macro calls the wrapper's own macro `$with` with the
//! signatures, one a line: the arguments are passed on by name, and the
//! point `p` (after the `;`, of type `&Self::Point`) last.

/// The [`crate::numerics::law::BalanceLaw`] methods both wrappers pass on.
macro_rules! law_methods {
    ($with:ident) => {
        $with! {
            fn breakpoints(&self) -> Vec<T>;
            fn length(&self) -> T;
            #[inline(always)] fn flux(&self, u: &State<T>; p) -> State<T>;
            fn flux_jacobian(&self, u: &State<T>; p) -> Matrix2<T>;
            fn source_uses_gradient(&self) -> bool;
            #[inline(always)] fn source_gradient_matrix(&self, u: &State<T>; p) -> Matrix2<T>;
            #[inline(always)] fn eigenvalues(&self, u: &State<T>; p) -> [T; 2];
            #[inline(always)] fn flux_and_eigenvalues(&self, u: &State<T>; p) -> (State<T>, [T; 2]);
            fn right_eigenvectors(&self, u: &State<T>; p) -> Matrix2<T>;
            fn left_eigenvectors(&self, u: &State<T>; p) -> Matrix2<T>;
            #[inline(always)] fn is_admissible(&self, u: &State<T>; p) -> bool;
            /// The wrapped model's family of steady states (with a loss:
            /// the loss vanishes at Q = 0, so the model's states at rest
            /// stay steady; its moving members balance the model's part
            /// without the loss).
            #[inline] fn equilibrium(&self, theta: T, flow: T; p) -> Option<(State<T>, State<T>)>;
            fn equilibrium_parameter(&self, u: &State<T>; p) -> Option<T>;
            fn has_moving_equilibria(&self) -> bool;
            #[inline(always)] fn equilibrium_flux_and_source(&self, u: &State<T>, du: &State<T>; p) -> (State<T>, State<T>);
        }
    };
}

/// The [`crate::physics::model::Model`] methods both wrappers pass on.
macro_rules! model_methods {
    ($with:ident) => {
        $with! {
            fn name(&self) -> &str;
            fn pressure(&self, u: &State<T>; p) -> T;
            fn pressure_gradient(&self, u: &State<T>; p) -> [T; 2];
            fn reference_area(&self; p) -> T;
            fn reference_radius(&self; p) -> T;
            fn reference_radius_derivative(&self; p) -> T;
            fn density(&self) -> T;
            fn integral_curve(&self, family: usize, start: &State<T>, a: T; p) -> Option<State<T>>;
        }
    };
}

pub(crate) use {law_methods, model_methods};
