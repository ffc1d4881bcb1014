//! One-dimensional meshes of [0, L].

use crate::Real;
use crate::error::{NumericsError, ParameterError, check};

/// Element nodes z_0 = 0 < z_1 < ... < z_N = L.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh<T> {
    nodes: Vec<T>,
}

impl<T: Real> Mesh<T> {
    /// N >= 1 uniform elements on [0, length].
    ///
    /// ```
    /// use bloodflow1d::numerics::mesh::Mesh;
    /// let m = Mesh::uniform(6.0, 3).unwrap();
    /// assert_eq!(m.nodes(), &[0.0, 2.0, 4.0, 6.0]);
    /// assert!(Mesh::<f64>::uniform(6.0, 0).is_err());
    /// ```
    pub fn uniform(length: T, elements: usize) -> Result<Self, ParameterError> {
        if elements == 0 {
            return Err(ParameterError::new("elements", 0.0, "at least 1 element"));
        }
        let l = check("length", length, "a positive length", |l| l > T::zero())?;
        let n = T::of_usize(elements);
        let nodes = (0..=elements)
            .map(|i| {
                if i == elements {
                    l
                } else {
                    l * T::of_usize(i) / n
                }
            })
            .collect();
        Ok(Self { nodes })
    }

    /// Given nodes: at least two, strictly increasing, finite, starting at 0.
    pub fn from_nodes(nodes: Vec<T>) -> Result<Self, ParameterError> {
        if nodes.len() < 2 {
            return Err(ParameterError::new(
                "nodes.len()",
                nodes.len() as f64,
                "at least 2 nodes (1 element)",
            ));
        }
        check("nodes[0]", nodes[0], "0 (meshes start at z = 0)", |z| {
            z == T::zero()
        })?;
        for w in nodes.windows(2) {
            check("nodes", w[1], "strictly increasing, finite nodes", |b| {
                b > w[0]
            })?;
        }
        Ok(Self { nodes })
    }

    /// Number of elements N.
    pub fn elements(&self) -> usize {
        self.nodes.len() - 1
    }

    /// The nodes.
    pub fn nodes(&self) -> &[T] {
        &self.nodes
    }

    /// Length L = z_N.
    pub fn length(&self) -> T {
        self.nodes[self.nodes.len() - 1]
    }

    /// Width of element e.
    pub fn width(&self, e: usize) -> T {
        self.nodes[e + 1] - self.nodes[e]
    }

    /// Smallest element width.
    pub fn min_width(&self) -> T {
        (0..self.elements())
            .map(|e| self.width(e))
            .fold(T::infinity(), T::min)
    }

    /// The element containing z (the last one for z = L), or `None` outside [0, L].
    pub fn locate(&self, z: T) -> Option<usize> {
        if !(z >= T::zero() && z <= self.length()) {
            return None;
        }
        let i = self.nodes.partition_point(|&x| x <= z);
        Some(i.saturating_sub(1).min(self.elements() - 1))
    }

    /// `elements` elements on [0, length] with a node at every breakpoint
    /// (ascending, inside (0, length)): each piece between breakpoints is
    /// divided uniformly, and the pieces share the elements in proportion
    /// to their lengths (at least one each; what rounding leaves over goes
    /// to the pieces with the widest elements, what it takes too many comes
    /// from those whose elements stay narrowest). Breakpoints within 1e-12 L of the one before share its node.
    /// Without breakpoints, the uniform mesh.
    ///
    /// ```
    /// use bloodflow1d::numerics::mesh::Mesh;
    /// let m = Mesh::uniform_with_breakpoints(5.0, 10, &[2.0, 3.0]).unwrap();
    /// assert_eq!(m.elements(), 10);
    /// assert_eq!(m.nodes()[4], 2.0);
    /// assert_eq!(m.nodes()[6], 3.0);
    /// assert!(Mesh::uniform_with_breakpoints(5.0, 2, &[2.0, 3.0]).is_err());
    /// ```
    pub fn uniform_with_breakpoints(
        length: T,
        elements: usize,
        breakpoints: &[T],
    ) -> Result<Self, ParameterError> {
        if breakpoints.is_empty() {
            return Self::uniform(length, elements);
        }
        let l = check("length", length, "a positive length", |l| l > T::zero())?;
        let mut ends = vec![T::zero()];
        let tolerance = T::resolvable(1e-12) * l;
        for &b in breakpoints {
            let last = ends[ends.len() - 1];
            if ends.len() > 1 && b >= last && b - last <= tolerance {
                // the same breakpoint up to rounding (one node serves both)
                continue;
            }
            check(
                "breakpoints",
                b,
                "ascending breakpoints inside (0, L)",
                |b| b > last && b < l,
            )?;
            ends.push(b);
        }
        ends.push(l);
        let pieces = ends.len() - 1;
        if elements < pieces {
            return Err(ParameterError::new(
                "elements",
                elements as f64,
                "at least one element between consecutive breakpoints",
            ));
        }
        let width = |k: usize| ends[k + 1] - ends[k];
        let share = T::of_usize(elements) / l;
        let mut counts: Vec<usize> = (0..pieces)
            .map(|k| ((width(k) * share).floor().as_f64() as usize).max(1))
            .collect();
        // the widest elements get one more, the narrowest give one up
        let element_width = |k: usize, n: usize| width(k) / T::of_usize(n);
        while counts.iter().sum::<usize>() < elements {
            let k = (0..pieces)
                .max_by(|&a, &b| {
                    let (wa, wb) = (element_width(a, counts[a]), element_width(b, counts[b]));
                    wa.partial_cmp(&wb).unwrap_or(core::cmp::Ordering::Equal)
                })
                .unwrap_or(0);
            counts[k] += 1;
        }
        while counts.iter().sum::<usize>() > elements {
            // the piece whose elements stay narrowest with one fewer
            let k = (0..pieces)
                .filter(|&k| counts[k] > 1)
                .min_by(|&a, &b| {
                    let wa = element_width(a, counts[a] - 1);
                    let wb = element_width(b, counts[b] - 1);
                    wa.partial_cmp(&wb).unwrap_or(core::cmp::Ordering::Equal)
                })
                .unwrap_or(0);
            counts[k] -= 1;
        }
        let mut nodes = vec![T::zero()];
        for (k, &n) in counts.iter().enumerate() {
            for i in 1..=n {
                nodes.push(if i == n {
                    ends[k + 1]
                } else {
                    ends[k] + width(k) * T::of_usize(i) / T::of_usize(n)
                });
            }
        }
        Self::from_nodes(nodes)
    }

    /// The interior node at each breakpoint (ascending, inside (0, L)),
    /// within 1e-12 L; [`NumericsError::BreakpointOffMesh`] for a
    /// breakpoint that is none.
    pub fn breakpoint_nodes(&self, breakpoints: &[T]) -> Result<Vec<usize>, NumericsError> {
        let tolerance = T::resolvable(1e-12) * self.length();
        let n = self.elements();
        breakpoints
            .iter()
            .map(|&z| {
                let i = self.nodes.partition_point(|&x| x < z);
                // the nearest node: i or the one before
                let candidates = [i.saturating_sub(1), i.min(n)];
                let nearest = candidates
                    .into_iter()
                    .min_by(|&a, &b| {
                        let (da, db) = ((self.nodes[a] - z).abs(), (self.nodes[b] - z).abs());
                        da.partial_cmp(&db).unwrap_or(core::cmp::Ordering::Equal)
                    })
                    .unwrap_or(0);
                let inside = nearest > 0 && nearest < n;
                if inside && (self.nodes[nearest] - z).abs() <= tolerance {
                    Ok(nearest)
                } else {
                    Err(NumericsError::BreakpointOffMesh {
                        z: z.as_f64(),
                        nearest_node: self.nodes[nearest].as_f64(),
                    })
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_share_the_elements_by_length() {
        let m = Mesh::<f64>::uniform_with_breakpoints(10.0, 100, &[2.0, 4.0, 7.0]).unwrap();
        assert_eq!(
            m.breakpoint_nodes(&[2.0, 4.0, 7.0]).unwrap(),
            vec![20, 40, 70]
        );
        assert!((m.min_width() - 0.1).abs() < 1e-15);
        // a short piece still gets one element, the long one the rest
        let m = Mesh::<f64>::uniform_with_breakpoints(1.0, 7, &[0.1]).unwrap();
        assert_eq!(m.elements(), 7);
        assert_eq!(m.nodes()[1], 0.1);
        assert!((m.width(1) - 0.15).abs() < 1e-15);
        // the widest element as narrow as the count allows: one fewer in
        // the 7 cm piece (7/6), not in the 2 cm one (2/1)
        let m = Mesh::<f64>::uniform_with_breakpoints(10.0, 10, &[0.5, 1.0, 3.0]).unwrap();
        let widths: Vec<f64> = (0..10).map(|e| m.width(e)).collect();
        assert!(widths.iter().all(|&w| w <= 7.0 / 6.0 + 1e-12), "{widths:?}");
        // breakpoints a rounding apart share one node
        let m = Mesh::uniform_with_breakpoints(1.0, 10, &[0.3, 0.1 + 0.2]).unwrap();
        assert_eq!(m.elements(), 10);
        assert_eq!(m.breakpoint_nodes(&[0.3, 0.1 + 0.2]).unwrap(), vec![3, 3]);
        assert!(Mesh::uniform_with_breakpoints(1.0, 10, &[0.5, 0.2]).is_err());
        assert!(Mesh::uniform_with_breakpoints(1.0, 10, &[1.0]).is_err());
    }

    #[test]
    fn a_breakpoint_between_nodes_is_named() {
        let m = Mesh::uniform(1.0, 4).unwrap();
        match m.breakpoint_nodes(&[0.3]) {
            Err(NumericsError::BreakpointOffMesh { z, nearest_node }) => {
                assert_eq!((z, nearest_node), (0.3, 0.25));
            }
            other => panic!("{other:?}"),
        }
        // the ends are not interior nodes
        assert!(m.breakpoint_nodes(&[1e-14]).is_err());
    }
}
