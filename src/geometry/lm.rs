//! The one Levenberg–Marquardt loop of the geometric fits (circle, cylinder): damped
//! Gauss–Newton on weighted normal equations, with the weights (Huber's, or none) recomputed
//! at each accepted estimate — iteratively reweighted least squares inside the damping loop.
//!
//! A maintained crate (`levenberg-marquardt`, the MINPACK port on nalgebra) was considered: it
//! minimises a fixed sum of squares, so weights that change with the estimate would have to be
//! folded into the residuals, which makes the problem it sees non-smooth and its convergence
//! tests wrong; and it ties the project to its nalgebra version. The loop below is 40 lines.

use nalgebra::{SMatrix, SVector};

/// A weighted least-squares problem in `P` parameters, linearised about an estimate.
pub trait Problem<const P: usize> {
    /// An estimate.
    type State: Clone;
    /// The weight of each residual at `state` (all 1 for plain least squares).
    fn weights(&self, state: &Self::State) -> Vec<f64>;
    /// JᵀWJ and JᵀWr at `state`, the Jacobian taken in the local parameters of [`Self::step`].
    fn normal_equations(
        &self,
        state: &Self::State,
        weights: &[f64],
    ) -> (SMatrix<f64, P, P>, SVector<f64, P>);
    /// The weighted sum of squared residuals at `state`.
    fn cost(&self, state: &Self::State, weights: &[f64]) -> f64;
    /// `state` moved by the local parameters `x`.
    fn step(&self, state: &Self::State, x: &SVector<f64, P>) -> Self::State;
}

/// Where the loop stopped.
#[derive(Debug, Clone)]
pub struct Solution<S> {
    /// The estimate.
    pub state: S,
    /// The weights at it.
    pub weights: Vec<f64>,
    /// Outer iterations taken.
    pub iterations: usize,
}

/// Most outer iterations.
pub const MAX_ITERATIONS: usize = 100;

/// Minimises `problem` from `start`: at most [`MAX_ITERATIONS`] steps, each damped (λ × the
/// diagonal, λ ×10 on a rejected try, ×0.3 on an accepted one, 30 tries), stopping when no step
/// lowers the cost or an accepted step is shorter than 1e-10 in the local parameters.
pub fn minimise<const P: usize, Q: Problem<P>>(problem: &Q, start: Q::State) -> Solution<Q::State> {
    let mut state = start;
    let mut weights = problem.weights(&state);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for it in 0..MAX_ITERATIONS {
        iterations = it + 1;
        let (jtj, jtr) = problem.normal_equations(&state, &weights);
        let before = problem.cost(&state, &weights);
        let mut step_norm = None;
        for _ in 0..30 {
            let mut a = jtj;
            for k in 0..P {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            // Solved as a dynamic matrix: the fixed-size LU needs trait bounds on P that a
            // const generic cannot state.
            let Some(x) = nalgebra::DMatrix::from_column_slice(P, P, a.as_slice())
                .lu()
                .solve(&nalgebra::DVector::from_column_slice((-jtr).as_slice()))
                .map(|x| SVector::<f64, P>::from_column_slice(x.as_slice()))
            else {
                break;
            };
            let next = problem.step(&state, &x);
            if problem.cost(&next, &weights) <= before {
                state = next;
                lambda = (lambda * 0.3).max(1e-12);
                step_norm = Some(x.norm());
                break;
            }
            lambda *= 10.0;
        }
        weights = problem.weights(&state);
        if step_norm.is_none_or(|s| s < 1e-10) {
            break;
        }
    }
    Solution {
        state,
        weights,
        iterations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = a e^(b x) through exact data: the loop recovers (a, b) from a poor start.
    struct Exponential {
        data: Vec<(f64, f64)>,
    }

    impl Problem<2> for Exponential {
        type State = (f64, f64);
        fn weights(&self, _: &(f64, f64)) -> Vec<f64> {
            vec![1.0; self.data.len()]
        }
        fn normal_equations(
            &self,
            &(a, b): &(f64, f64),
            w: &[f64],
        ) -> (SMatrix<f64, 2, 2>, SVector<f64, 2>) {
            let mut jtj = SMatrix::<f64, 2, 2>::zeros();
            let mut jtr = SVector::<f64, 2>::zeros();
            for (&(x, y), wi) in self.data.iter().zip(w) {
                let e = (b * x).exp();
                let j = SVector::<f64, 2>::new(e, a * x * e);
                jtj += j * j.transpose() * *wi;
                jtr += j * ((a * e - y) * wi);
            }
            (jtj, jtr)
        }
        fn cost(&self, &(a, b): &(f64, f64), w: &[f64]) -> f64 {
            self.data
                .iter()
                .zip(w)
                .map(|(&(x, y), wi)| wi * (a * (b * x).exp() - y).powi(2))
                .sum()
        }
        fn step(&self, &(a, b): &(f64, f64), x: &SVector<f64, 2>) -> (f64, f64) {
            (a + x[0], b + x[1])
        }
    }

    #[test]
    fn recovers_an_exponential_from_a_poor_start() {
        let data = (0..20)
            .map(|i| {
                let x = i as f64 * 0.1;
                (x, 2.5 * (-1.3 * x).exp())
            })
            .collect();
        let s = minimise(&Exponential { data }, (1.0, 0.0));
        assert!(
            (s.state.0 - 2.5).abs() < 1e-9 && (s.state.1 + 1.3).abs() < 1e-9,
            "{:?} after {} iterations",
            s.state,
            s.iterations
        );
    }
}
