//! One-dimensional meshes of [0, L].

use crate::Real;
use crate::error::{ParameterError, check};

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
}
