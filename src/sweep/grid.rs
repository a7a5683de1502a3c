//! The grid of a sweep (every combination of the axes' values, the first axis outermost) and
//! its shards (`--shard I/N`: the points whose 0-based index i has i mod N = I − 1).

use super::spec::Axis;
use crate::error::{Error, Result};

/// The largest grid a sweep accepts (the product of the axes' lengths).
pub const MAX_POINTS: usize = 100_000;

/// The number of grid points (the product of the axes' lengths), capped at [`MAX_POINTS`].
pub fn grid_len(axes: &[Axis]) -> Result<usize> {
    axes.iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()).filter(|&n| n <= MAX_POINTS))
        .ok_or_else(|| Error::Argument(format!("the sweep grid has more than {MAX_POINTS} points")))
}

/// The values of grid point `index` (0-based, grid order: the first axis outermost), one per axis.
/// `index` must be below [`grid_len`].
pub fn point_values(axes: &[Axis], index: usize) -> Vec<String> {
    let mut rest = index;
    let mut values = vec![String::new(); axes.len()];
    for (slot, axis) in values.iter_mut().zip(axes).rev() {
        let len = axis.values.len().max(1);
        *slot = axis.values.get(rest % len).cloned().unwrap_or_default();
        rest /= len;
    }
    values
}

/// Every point of the grid in grid order, each as its values (one per axis).
pub fn grid(axes: &[Axis]) -> Result<Vec<Vec<String>>> {
    let n = grid_len(axes)?;
    Ok((0..n).map(|i| point_values(axes, i)).collect())
}

/// `plan.horizon=20, target.tumble_rate=0.01` for point `index`.
pub fn describe(axes: &[Axis], index: usize) -> String {
    axes.iter()
        .zip(point_values(axes, index))
        .map(|(a, v)| format!("{}={v}", a.key))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One of N interleaved parts of a grid: shard I (1-based) holds the points whose 0-based index
/// i has i mod N = I − 1, so every shard gets a share of each region of the grid (the cost of a
/// point usually changes smoothly along the axes). `1/1` is the whole grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

fn bad_shard(text: &str, why: impl std::fmt::Display) -> Error {
    Error::Argument(format!(
        "--shard {text:?}: {why} (expected I/N with 1 ≤ I ≤ N, e.g. --shard 2/8)"
    ))
}

impl Shard {
    /// The whole grid (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count` (1 ≤ index ≤ count), else `None`.
    pub fn new(index: usize, count: usize) -> Option<Shard> {
        (1..=count).contains(&index).then_some(Shard { index, count })
    }

    /// Parses `I/N` (surrounding spaces allowed). Anything else is an [`Error::Argument`] that
    /// quotes the spec.
    pub fn parse(text: &str) -> Result<Shard> {
        let Some((i, n)) = text.split_once('/') else {
            return Err(bad_shard(text, "no '/'"));
        };
        let number = |part: &str, name: &str| {
            part.trim().parse::<usize>().map_err(|e| {
                let why = match e.kind() {
                    std::num::IntErrorKind::PosOverflow => "is too large",
                    _ => "is not a whole number",
                };
                bad_shard(text, format!("{name} {:?} {why}", part.trim()))
            })
        };
        let (i, n) = (number(i, "I")?, number(n, "N")?);
        if n == 0 {
            return Err(bad_shard(text, "N must be at least 1"));
        }
        Shard::new(i, n).ok_or_else(|| {
            bad_shard(text, format!("I must be between 1 and N = {n} (shards are numbered from 1)"))
        })
    }

    /// I, 1-based.
    pub fn index(self) -> usize {
        self.index
    }

    /// N.
    pub fn count(self) -> usize {
        self.count
    }

    /// True for `1/1`.
    pub fn is_whole(self) -> bool {
        self.count == 1
    }

    /// Whether grid point `point` (0-based) belongs to this shard.
    pub fn contains(self, point: usize) -> bool {
        point % self.count == self.index - 1
    }

    /// The shard's points of a grid of `len` points, in grid order.
    pub fn points(self, len: usize) -> impl Iterator<Item = usize> {
        (self.index - 1..len).step_by(self.count)
    }

    /// How many of a grid's `len` points the shard holds.
    pub fn len(self, len: usize) -> usize {
        if len < self.index { 0 } else { (len - self.index) / self.count + 1 }
    }

    /// `--shard 2/3`, or `the whole grid` for `1/1` (for messages).
    pub fn describe(self) -> String {
        if self.is_whole() { "the whole grid".to_string() } else { format!("--shard {self}") }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_order() {
        let axes = vec![
            Axis { key: "a".into(), values: vec!["1".into(), "2".into()] },
            Axis { key: "b".into(), values: vec!["x".into(), "y".into(), "z".into()] },
        ];
        let g = grid(&axes).unwrap_or_default();
        let flat: Vec<String> = g.iter().map(|p| p.join("")).collect();
        assert_eq!(flat, ["1x", "1y", "1z", "2x", "2y", "2z"]);
        assert_eq!(describe(&axes, 4), "a=2, b=y");
    }

    #[test]
    fn shards_partition_the_grid() {
        for n in 1..=7 {
            let mut seen = vec![0; 20];
            for i in 1..=n {
                let shard = Shard::new(i, n).expect("valid shard");
                let points: Vec<usize> = shard.points(20).collect();
                assert_eq!(points.len(), shard.len(20));
                for p in points {
                    assert!(shard.contains(p));
                    seen[p] += 1;
                }
            }
            assert!(seen.iter().all(|&k| k == 1), "{n} shards: {seen:?}");
        }
        let s = Shard::parse(" 2/3 ").expect("parses");
        assert_eq!(s.points(8).collect::<Vec<_>>(), [1, 4, 7]);
        assert_eq!(s.to_string(), "2/3");
        assert_eq!(Shard::parse("4/4").map(Shard::describe).ok(), Some("--shard 4/4".into()));
        assert_eq!(Shard::WHOLE.describe(), "the whole grid");
        assert_eq!(Shard::new(5, 4), None);
    }

    #[test]
    fn bad_shards() {
        for (text, why) in [
            ("3", "no '/'"),
            ("a/3", "I \"a\" is not a whole number"),
            ("1/x", "N \"x\" is not a whole number"),
            ("-1/3", "I \"-1\" is not a whole number"),
            ("1/100000000000000000000", "N \"100000000000000000000\" is too large"),
            ("1/0", "N must be at least 1"),
            ("0/3", "I must be between 1 and N = 3"),
            ("4/3", "I must be between 1 and N = 3"),
        ] {
            match Shard::parse(text) {
                Err(Error::Argument(m)) => {
                    assert!(m.starts_with(&format!("--shard {text:?}: {why}")), "{m}")
                }
                other => panic!("{text}: {other:?}"),
            }
        }
    }
}
