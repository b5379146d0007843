//! The lid-driven cavity: the velocity along the unit square's centre lines — u(y) on
//! x = 1/2 and v(x) on y = 1/2, the mean of the particles within half a spacing of the
//! line in each lattice row (column) — averaged over the last part of a run, its steady
//! change over that part, and the comparison with Ghia, Ghia & Shin 1982 at Re = 100
//! (assets/data/ghia_cavity_re100.csv).

/// A profile along a line: (position along it, velocity component).
pub type Line = Vec<(f64, f64)>;

/// u(y) on x = 1/2 and v(x) on y = 1/2.
pub type CentreLines = [Line; 2];

/// The data file of Ghia et al.'s Re = 100 centre lines.
const GHIA: &str = include_str!("../../assets/data/ghia_cavity_re100.csv");

/// Ghia et al.'s points of `line` ("u": (y, u) on x = 1/2; "v": (x, v) on y = 1/2).
pub fn ghia(line: &str) -> Vec<(f64, f64)> {
    super::data::series(GHIA, line)
}

/// The two centre-line profiles of a state in the square [0, side]²: (s, mean) per
/// lattice row (u on the vertical line) and per column (v on the horizontal line).
pub fn centre_lines(pos: &[[f32; 2]], vel: &[[f32; 2]], dx: f64, side: f64) -> CentreLines {
    let bins = (side / dx).round().max(1.0) as usize;
    let mut sums = [vec![(0.0, 0u32); bins], vec![(0.0, 0u32); bins]];
    let mid = 0.5 * side;
    for (x, v) in pos.iter().zip(vel) {
        let (px, py) = (f64::from(x[0]), f64::from(x[1]));
        // u on x = 1/2, binned by y; v on y = 1/2, binned by x.
        for (line, across, along, value) in [(0, px, py, v[0]), (1, py, px, v[1])] {
            let k = (along / dx).floor();
            if (across - mid).abs() <= 0.5 * dx && k >= 0.0 && (k as usize) < bins {
                let s = &mut sums[line][k as usize];
                s.0 += f64::from(value);
                s.1 += 1;
            }
        }
    }
    sums.map(|line| {
        line.iter()
            .enumerate()
            .filter(|(_, s)| s.1 > 0)
            .map(|(k, s)| ((k as f64 + 0.5) * dx, s.0 / f64::from(s.1)))
            .collect()
    })
}

/// The mean of profiles sampled on the same points (the points of the first).
pub fn mean_profile(profiles: &[&Vec<(f64, f64)>]) -> Vec<(f64, f64)> {
    let Some(first) = profiles.first() else { return Vec::new() };
    first
        .iter()
        .enumerate()
        .map(|(k, (s, _))| {
            let vals: Vec<f64> = profiles.iter().filter_map(|p| p.get(k).map(|q| q.1)).collect();
            (*s, vals.iter().sum::<f64>() / vals.len() as f64)
        })
        .collect()
}

/// ‖a − b‖₂ / ‖b‖₂ over the points both have (by index).
pub fn relative_change(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let (num, den) = a.iter().zip(b).fold((0.0, 0.0), |(n, d), (p, q)| (n + (p.1 - q.1).powi(2), d + q.1 * q.1));
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        0.0
    }
}

/// max_k |profile(s_k) − ghia_k| over Ghia's points inside the profile's range, the
/// profile interpolated linearly (lid speed 1: an absolute error in units of the lid's).
pub fn ghia_linf(profile: &[(f64, f64)], ghia: &[(f64, f64)]) -> Option<f64> {
    let errors: Vec<f64> = ghia
        .iter()
        .filter_map(|&(s, g)| {
            let k = profile.windows(2).position(|w| w[0].0 <= s && s <= w[1].0)?;
            let ((s0, v0), (s1, v1)) = (profile[k], profile[k + 1]);
            Some((v0 + (v1 - v0) * (s - s0) / (s1 - s0) - g).abs())
        })
        .collect();
    errors.into_iter().reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_and_the_centre_lines() {
        assert_eq!(ghia("u").len(), 17);
        assert_eq!(ghia("v").len(), 17);
        assert_eq!(ghia("u")[8], (0.5, -0.20581));
        let pos = [[0.5f32, 0.25], [0.52, 0.25], [0.25, 0.5], [0.9, 0.9]];
        let vel = [[1.0f32, 0.0], [3.0, 5.0], [0.0, 4.0], [9.0, 9.0]];
        let [u, v] = centre_lines(&pos, &vel, 0.1, 1.0);
        assert_eq!(u, vec![(0.25, 2.0)]);
        assert_eq!(v, vec![(0.25, 4.0)]);
        assert_eq!(relative_change(&u, &u), 0.0);
        assert_eq!(ghia_linf(&[(0.0, 0.0), (1.0, 1.0)], &[(0.5, 0.25)]), Some(0.25));
    }
}
