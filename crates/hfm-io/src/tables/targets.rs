//! A list of targets (`hfm reach --targets FILE.csv`): a CSV with columns
//! `x` and `y` (m, in the plane of the chain), one target per row; other
//! columns, `#` lines and blank lines are ignored.

use super::Table;
use crate::error::Result;
use std::path::Path;

/// Read the targets of `path`, in the order of the file.
pub fn read_targets(path: &Path) -> Result<Vec<[f64; 2]>> {
    let csv = Table::read(path, &["x", "y"])?;
    let (cx, cy) = (csv.col("x"), csv.col("y"));
    (0..csv.rows.len())
        .map(|i| Ok([csv.num(i, cx)?, csv.num(i, cy)?]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_are_read_by_column_name_and_a_bad_cell_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "# two targets\nlabel,y,x\na,-0.1,0.05\n\nb,0.2,-0.3\n").unwrap();
        assert_eq!(read_targets(&p).unwrap(), vec![[0.05, -0.1], [-0.3, 0.2]]);
        std::fs::write(&p, "x,y\n0.1,zero\n").unwrap();
        let e = read_targets(&p).unwrap_err().to_string();
        assert!(e.contains("zero") && e.contains("row 1"), "{e}");
        std::fs::write(&p, "x,z\n0.1,0\n").unwrap();
        let e = read_targets(&p).unwrap_err().to_string();
        assert!(e.contains("y"), "{e}");
    }
}
