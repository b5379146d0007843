//! Published data shipped under assets/data/ as CSV: `#` comment lines naming the source,
//! a header line, then rows `series,a,b` (the name of a series and one point of it).

/// The points (a, b) of `series` in `csv`, in the file's order (comments, the header and
/// rows that do not read as numbers are skipped).
pub fn series(csv: &str, series: &str) -> Vec<(f64, f64)> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split(',');
            let name = f.next()?;
            let a: f64 = f.next()?.trim().parse().ok()?;
            let b: f64 = f.next()?.trim().parse().ok()?;
            (name == series).then_some((a, b))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn rows_of_one_series() {
        let csv = "# source\nseries,x,y\na,1,2\nb,3,4\na,5,6\n";
        assert_eq!(super::series(csv, "a"), vec![(1.0, 2.0), (5.0, 6.0)]);
        assert!(super::series(csv, "c").is_empty());
    }
}
