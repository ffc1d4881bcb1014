//! A wall made of segments of different tube laws along the vessel.

use super::{GeometryPoint, WallLaw};
use crate::Real;
use crate::error::{ParameterError, check};

/// Tube laws by segment: law k holds on [s_k, s_(k+1)), with s_0 = 0 and
/// the last one up to L. The starts s_1, s_2, ... are breakpoints of the
/// vessel ([`WallLaw::breakpoints`]): the wall's properties may jump there
/// at fixed R0 (a stented segment three times as stiff, a graft), and the
/// solvers couple the two sides through the law's steady states. Every
/// evaluation looks up its segment, which costs some speed against the
/// plain law (docs/performance.md): use it where the properties jump.
///
/// ```
/// use bloodflow1d::physics::wall::{GeometryPoint, SegmentedWall, SqrtAreaWall, WallLaw};
/// let artery = SqrtAreaWall::new(2.0e5_f64, 0.0)?;
/// let stent = SqrtAreaWall::new(6.0e5, 0.0)?;
/// let wall = SegmentedWall::new(vec![(0.0, artery), (2.0, stent), (3.0, artery)])?;
/// assert_eq!(wall.breakpoints(), vec![2.0, 3.0]);
/// let at = |z, from_left| GeometryPoint { z, radius: 0.18, from_left, ..Default::default() };
/// let a = 0.12;
/// // at z = 2 the stent from the right, the artery from the left
/// assert_eq!(wall.pressure(a, &wall.point(&at(2.0, false))), stent.pressure(a, &stent.point(&at(2.0, false))));
/// assert_eq!(wall.pressure(a, &wall.point(&at(2.0, true))), artery.pressure(a, &artery.point(&at(2.0, true))));
/// # Ok::<(), bloodflow1d::ParameterError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentedWall<W, T> {
    walls: Vec<W>,
    /// s_k of every segment (s_0 = 0).
    starts: Vec<T>,
}

/// Data of [`SegmentedWall`] at one location: the segment and its law's data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentPoint<P> {
    /// Which segment's law holds.
    pub segment: usize,
    /// That law's data.
    pub wall: P,
}

impl<T: Real, W: WallLaw<T>> SegmentedWall<W, T> {
    /// Segments as (start, law), the first starting at 0, the starts
    /// strictly increasing and finite.
    pub fn new(segments: Vec<(T, W)>) -> Result<Self, ParameterError> {
        let Some(&(first, _)) = segments.first() else {
            return Err(ParameterError::new(
                "segments.len()",
                0.0,
                "at least one segment",
            ));
        };
        check(
            "segments[0].0",
            first,
            "0 (the first segment starts at z = 0)",
            |s| s == T::zero(),
        )?;
        for w in segments.windows(2) {
            check(
                "segment start",
                w[1].0,
                "strictly increasing, finite segment starts",
                |s| s > w[0].0 && s.is_finite(),
            )?;
        }
        let (starts, walls) = segments.into_iter().unzip();
        Ok(Self { walls, starts })
    }

    /// The laws, by segment.
    pub fn walls(&self) -> &[W] {
        &self.walls
    }

    /// The starts s_k of the segments.
    pub fn starts(&self) -> &[T] {
        &self.starts
    }

    /// The segment holding at z (from the left at a start if `from_left`).
    fn segment(&self, z: T, from_left: bool) -> usize {
        let rest = &self.starts[1..];
        if from_left {
            rest.partition_point(|&s| s < z)
        } else {
            rest.partition_point(|&s| s <= z)
        }
    }
}

impl<T: Real, W: WallLaw<T>> WallLaw<T> for SegmentedWall<W, T> {
    type Point = SegmentPoint<W::Point>;

    fn point(&self, geometry: &GeometryPoint<T>) -> Self::Point {
        let segment = self.segment(geometry.z, geometry.from_left);
        SegmentPoint {
            segment,
            wall: self.walls[segment].point(geometry),
        }
    }
    fn breakpoints(&self) -> Vec<T> {
        self.starts[1..].to_vec()
    }
    #[inline]
    fn pressure(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].pressure(area, &p.wall)
    }
    #[inline]
    fn pressure_derivative(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].pressure_derivative(area, &p.wall)
    }
    fn wave_speed_integral(&self, a0: T, a1: T, inv_density: T, p: &Self::Point) -> Option<T> {
        self.walls[p.segment].wave_speed_integral(a0, a1, inv_density, &p.wall)
    }
    #[inline]
    fn area_stiffness(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].area_stiffness(area, &p.wall)
    }
    fn area(&self, pressure: T, p: &Self::Point) -> Option<T> {
        self.walls[p.segment].area(pressure, &p.wall)
    }
    fn reference_area(&self, p: &Self::Point) -> T {
        self.walls[p.segment].reference_area(&p.wall)
    }
    #[inline]
    fn flux_potential(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].flux_potential(area, &p.wall)
    }
    #[inline]
    fn geometric_source(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].geometric_source(area, &p.wall)
    }
    fn geometric_source_derivative(&self, area: T, p: &Self::Point) -> T {
        self.walls[p.segment].geometric_source_derivative(area, &p.wall)
    }
    #[inline]
    fn flux_potential_and_area_stiffness(&self, area: T, p: &Self::Point) -> (T, T) {
        self.walls[p.segment].flux_potential_and_area_stiffness(area, &p.wall)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::wall::SqrtAreaWall;

    #[test]
    fn segments_are_validated() {
        let w = SqrtAreaWall::new(1.0, 0.0).unwrap();
        assert!(SegmentedWall::<SqrtAreaWall<f64>, f64>::new(vec![]).is_err());
        let e = SegmentedWall::new(vec![(0.5, w)]).unwrap_err();
        assert_eq!(e.parameter, "segments[0].0");
        assert!(SegmentedWall::new(vec![(0.0, w), (1.0, w), (1.0, w)]).is_err());
        assert!(SegmentedWall::new(vec![(0.0, w), (f64::NAN, w)]).is_err());
    }

    #[test]
    fn each_side_of_a_start_sees_its_own_law() {
        let soft = SqrtAreaWall::new(1.0, 0.0).unwrap();
        let stiff = SqrtAreaWall::new(3.0, 0.0).unwrap();
        let wall = SegmentedWall::new(vec![(0.0, soft), (1.0, stiff)]).unwrap();
        let g = |z, from_left| GeometryPoint {
            z,
            radius: 0.5,
            from_left,
            ..Default::default()
        };
        let stiffness = |z, from_left| {
            let p = wall.point(&g(z, from_left));
            (p.segment, p.wall.stiffness)
        };
        assert_eq!(stiffness(0.0, false), (0, 1.0));
        assert_eq!(stiffness(0.999, false), (0, 1.0));
        assert_eq!(stiffness(1.0, true), (0, 1.0));
        assert_eq!(stiffness(1.0, false), (1, 3.0));
        assert_eq!(stiffness(2.0, true), (1, 3.0));
        // the law's answers are the segment's own
        let p = wall.point(&g(1.5, false));
        let area = wall.area(0.2, &p).unwrap();
        assert_eq!(area, stiff.area(0.2, &stiff.point(&g(1.5, false))).unwrap());
    }
}
