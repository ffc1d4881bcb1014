//! Which vessel ends meet where: a graph of vessel ends and junctions,
//! kept apart from the vessels themselves (a [`Topology`] knows how many
//! vessels there are and which of their ends are joined, nothing about
//! their geometry or physics).
//!
//! May import: the scalar-free parts of the numerics ([`Side`]) and
//! [`crate::error`].

use std::collections::BTreeMap;

use crate::error::Error;
use crate::numerics::ends::Side;

/// One end of one vessel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VesselEnd {
    /// The vessel's index (in the order the vessels were added).
    pub vessel: usize,
    /// Which end: `Left` (z = 0, the inlet) or `Right` (z = L, the outlet).
    pub side: Side,
}

impl VesselEnd {
    /// The inlet (z = 0) of vessel `vessel`.
    pub fn inlet(vessel: usize) -> Self {
        Self {
            vessel,
            side: Side::Left,
        }
    }

    /// The outlet (z = L) of vessel `vessel`.
    pub fn outlet(vessel: usize) -> Self {
        Self {
            vessel,
            side: Side::Right,
        }
    }
}

/// What lies beyond one vessel end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndRole {
    /// A boundary of the network (an inlet or outlet condition).
    Boundary,
    /// The `position`-th end of junction `junction`.
    Junction {
        /// The junction's index.
        junction: usize,
        /// The end's position in the junction's list.
        position: usize,
    },
}

/// The vessels' connectivity: every vessel end is either a boundary of the
/// network or belongs to exactly one junction of two or more ends (two for
/// a change of properties, three for a bifurcation or a conjunction, any
/// number for an n-way junction); the network is connected.
///
/// ```
/// use bloodflow1d::network::topology::{Topology, VesselEnd};
/// // a bifurcation: vessel 0 splits into 1 and 2
/// let t = Topology::new(3, vec![vec![VesselEnd::outlet(0), VesselEnd::inlet(1),
///     VesselEnd::inlet(2)]])?;
/// assert_eq!(t.boundary_ends().count(), 3);
/// // the same from openBF's node numbers (sn, tn)
/// let u = Topology::from_nodes(&[(1, 2), (2, 3), (2, 4)])?;
/// assert_eq!(u.junctions(), t.junctions());
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    vessels: usize,
    junctions: Vec<Vec<VesselEnd>>,
    roles: Vec<[EndRole; 2]>,
}

impl Topology {
    /// A topology of `vessels` vessels joined at `junctions` (each a list
    /// of the ends that meet there); every end not listed is a boundary.
    ///
    /// Fails (naming the junction and the end) if a junction has fewer
    /// than two ends or names a vessel that does not exist, if an end
    /// belongs to two junctions or twice to one, if both ends of one vessel
    /// meet at one junction, or if the network is not connected (a vessel
    /// that no path of junctions reaches from vessel 0).
    pub fn new(vessels: usize, junctions: Vec<Vec<VesselEnd>>) -> Result<Self, Error> {
        if vessels == 0 {
            return Err(Error::Configuration(
                "a network needs at least one vessel".into(),
            ));
        }
        let mut roles = vec![[EndRole::Boundary; 2]; vessels];
        for (j, ends) in junctions.iter().enumerate() {
            if ends.len() < 2 {
                return Err(Error::Configuration(format!(
                    "junction {j} joins {} vessel end(s); a junction joins at least two",
                    ends.len()
                )));
            }
            for (position, end) in ends.iter().enumerate() {
                if end.vessel >= vessels {
                    return Err(Error::Configuration(format!(
                        "junction {j} names vessel {}, but the network has {vessels} vessels",
                        end.vessel
                    )));
                }
                if ends[..position].iter().any(|e| e.vessel == end.vessel) {
                    return Err(Error::Configuration(format!(
                        "junction {j} joins vessel {} to itself (both ends, or one end twice)",
                        end.vessel
                    )));
                }
                let role = &mut roles[end.vessel][end.side as usize];
                if let EndRole::Junction { junction, .. } = *role {
                    return Err(Error::Configuration(format!(
                        "the {} of vessel {} belongs to junctions {junction} and {j}; an end \
                         belongs to at most one junction",
                        end.side.name(),
                        end.vessel
                    )));
                }
                *role = EndRole::Junction {
                    junction: j,
                    position,
                };
            }
        }
        let topology = Self {
            vessels,
            junctions,
            roles,
        };
        topology.check_connected()?;
        Ok(topology)
    }

    /// The topology of an openBF model: vessel i runs from node `sn` to
    /// node `tn` (`nodes[i] = (sn, tn)`); a node shared by two or more
    /// vessel ends is a junction (numbered in increasing node order), a
    /// node of one end is a boundary.
    pub fn from_nodes(nodes: &[(usize, usize)]) -> Result<Self, Error> {
        let mut at: BTreeMap<usize, Vec<VesselEnd>> = BTreeMap::new();
        for (i, &(sn, tn)) in nodes.iter().enumerate() {
            if sn == tn {
                return Err(Error::Configuration(format!(
                    "vessel {i} starts and ends at node {sn}"
                )));
            }
            at.entry(sn).or_default().push(VesselEnd::inlet(i));
            at.entry(tn).or_default().push(VesselEnd::outlet(i));
        }
        let junctions = at.into_values().filter(|ends| ends.len() > 1).collect();
        Self::new(nodes.len(), junctions)
    }

    fn check_connected(&self) -> Result<(), Error> {
        let mut reached = vec![false; self.vessels];
        let mut stack = vec![0];
        reached[0] = true;
        while let Some(v) = stack.pop() {
            for role in self.roles[v] {
                if let EndRole::Junction { junction, .. } = role {
                    for e in &self.junctions[junction] {
                        if !reached[e.vessel] {
                            reached[e.vessel] = true;
                            stack.push(e.vessel);
                        }
                    }
                }
            }
        }
        match reached.iter().position(|r| !r) {
            None => Ok(()),
            Some(v) => Err(Error::Configuration(format!(
                "vessel {v} is not connected to vessel 0 through junctions; a network is \
                 one connected tree (or graph) of vessels"
            ))),
        }
    }

    /// Number of vessels.
    pub fn vessels(&self) -> usize {
        self.vessels
    }

    /// The junctions, each the list of ends that meet there.
    pub fn junctions(&self) -> &[Vec<VesselEnd>] {
        &self.junctions
    }

    /// The ends that meet at junction `j`, with the vessels named by
    /// `names`: `parent outlet, d1 inlet, ...` (panics if `j` is not a
    /// junction index).
    pub(crate) fn junction_label(&self, j: usize, names: &[String]) -> String {
        self.junctions[j]
            .iter()
            .map(|e| format!("{} {}", names[e.vessel], e.side.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// What lies beyond an end.
    pub fn role(&self, end: VesselEnd) -> EndRole {
        self.roles[end.vessel][end.side as usize]
    }

    /// The ends that are boundaries of the network, vessel by vessel,
    /// inlet first.
    pub fn boundary_ends(&self) -> impl Iterator<Item = VesselEnd> + '_ {
        (0..self.vessels).flat_map(move |v| {
            Side::BOTH
                .into_iter()
                .map(move |side| VesselEnd { vessel: v, side })
                .filter(|&e| self.role(e) == EndRole::Boundary)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_of_three_has_two_boundaries_and_two_junctions() {
        let t = Topology::from_nodes(&[(1, 2), (2, 3), (3, 4)]).unwrap();
        assert_eq!(t.junctions().len(), 2);
        let b: Vec<_> = t.boundary_ends().collect();
        assert_eq!(b, vec![VesselEnd::inlet(0), VesselEnd::outlet(2)]);
        assert_eq!(
            t.role(VesselEnd::inlet(1)),
            EndRole::Junction {
                junction: 0,
                position: 1
            }
        );
    }

    #[test]
    fn invalid_topologies_are_refused_with_the_reason() {
        let msg = |r: Result<Topology, Error>| r.unwrap_err().to_string();
        assert!(msg(Topology::new(2, vec![vec![VesselEnd::outlet(0)]])).contains("at least two"));
        assert!(
            msg(Topology::new(
                2,
                vec![vec![VesselEnd::outlet(0), VesselEnd::inlet(5)]]
            ))
            .contains("vessel 5")
        );
        let twice = vec![
            vec![VesselEnd::outlet(0), VesselEnd::inlet(1)],
            vec![VesselEnd::outlet(0), VesselEnd::inlet(2)],
        ];
        assert!(msg(Topology::new(3, twice)).contains("junctions 0 and 1"));
        assert!(
            msg(Topology::new(
                1,
                vec![vec![VesselEnd::outlet(0), VesselEnd::inlet(0)]]
            ))
            .contains("to itself")
        );
        // vessel 2 hangs on nothing
        let orphan = Topology::from_nodes(&[(1, 2), (2, 3), (7, 8)]);
        assert!(msg(orphan).contains("vessel 2 is not connected"));
        assert!(msg(Topology::from_nodes(&[(1, 1)])).contains("starts and ends"));
    }

    #[test]
    fn conjunction_and_n_way_junctions_are_allowed() {
        // two vessels join into one, which splits into four
        let t = Topology::from_nodes(&[(1, 3), (2, 3), (3, 4), (4, 5), (4, 6), (4, 7), (4, 8)])
            .unwrap();
        assert_eq!(t.junctions()[0].len(), 3);
        assert_eq!(t.junctions()[1].len(), 5);
        assert_eq!(t.boundary_ends().count(), 6);
    }
}
