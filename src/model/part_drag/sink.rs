//! Where a state derivative hands over the part drags it evaluates, for the parts' own wrenches
//! at the same state (the connection loads): one concrete type, so the derivative has one
//! compiled copy whether or not anyone takes the drags.

use crate::base::math::Vector6;

/// Part `i`'s drag goes to `drags[i]` (nowhere when `drags` is shorter), counted.
#[derive(Debug)]
pub struct DragSink<'a> {
    drags: &'a mut [Vector6],
    handed: usize,
}

impl<'a> DragSink<'a> {
    /// A sink that keeps each part's drag in `drags` (indexed by part).
    pub fn new(drags: &'a mut [Vector6]) -> Self {
        Self { drags, handed: 0 }
    }

    /// A sink that keeps nothing.
    pub fn none() -> DragSink<'static> {
        DragSink { drags: &mut [], handed: 0 }
    }

    /// Keep part `i`'s drag `f` (if there is room for it).
    #[inline]
    pub fn take(&mut self, i: usize, f: &Vector6) {
        if let Some(d) = self.drags.get_mut(i) {
            *d = *f;
            self.handed += 1;
        }
    }

    /// How many drags were kept.
    pub fn handed(&self) -> usize {
        self.handed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_what_fits_and_counts_it() {
        let mut buf = [Vector6::zeros(); 2];
        let mut s = DragSink::new(&mut buf);
        s.take(1, &Vector6::repeat(2.0));
        s.take(5, &Vector6::repeat(9.0));
        assert_eq!(s.handed(), 1);
        assert_eq!(buf[1], Vector6::repeat(2.0));
        assert_eq!(buf[0], Vector6::zeros());
        let mut none = DragSink::none();
        none.take(0, &Vector6::repeat(1.0));
        assert_eq!(none.handed(), 0);
    }
}
