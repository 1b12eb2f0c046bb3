//! A table of flat JSON records as CSV: one row per record, the given
//! columns in their order. Numbers with the shortest digits that read back
//! to the same bits, booleans as `true`/`false`, text as it is (quoted if it
//! holds a comma or a quote), a missing value or null as an empty cell.

use crate::format_f64;
use serde_json::Value;
use std::io::{self, Write};

/// Write `records` (JSON objects) as CSV with `columns`.
pub fn write_records(w: &mut impl Write, columns: &[&str], records: &[Value]) -> io::Result<()> {
    writeln!(w, "{}", columns.join(","))?;
    let mut line = String::new();
    for r in records {
        line.clear();
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            match r.get(c) {
                Some(Value::Number(n)) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
                    (Some(u), _, _) => line.push_str(&u.to_string()),
                    (None, Some(i), _) => line.push_str(&i.to_string()),
                    (_, _, Some(f)) => line.push_str(&format_f64(f)),
                    _ => {}
                },
                Some(Value::Bool(b)) => line.push_str(if *b { "true" } else { "false" }),
                Some(Value::String(s)) if s.contains([',', '"', '\n']) => {
                    line.push('"');
                    line.push_str(&s.replace('"', "\"\""));
                    line.push('"');
                }
                Some(Value::String(s)) => line.push_str(s),
                _ => {}
            }
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn records_become_rows_in_the_columns_order() {
        let rows = [
            json!({"b": 0.1, "a": 3, "c": "tip-heavy", "d": true, "e": null}),
            json!({"a": -1, "b": 1e-300, "c": "x,\"y\"", "d": false}),
        ];
        let mut out = Vec::new();
        write_records(&mut out, &["a", "b", "c", "d", "e"], &rows).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "a,b,c,d,e\n3,0.1,tip-heavy,true,\n-1,1e-300,\"x,\"\"y\"\"\",false,\n"
        );
    }
}
