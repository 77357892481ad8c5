//! Time tables in scenarios (waypoints `t,x,y`, open-loop inputs `t,F,w1c`), given inline as an
//! array of rows or as the path of a CSV file relative to the scenario file.

use std::path::Path;

use toml::Value;

use super::reader::{self, Diagnostics, Rule, Section};

/// Reads the table at `key` with `columns` (the first is the time). Errors name the key and,
/// for CSV files, the file, line and column. Checks that times increase strictly and that there
/// are at least `min_rows` rows.
pub fn read_rows(
    sec: &mut Section,
    d: &mut Diagnostics,
    key: &'static str,
    columns: [&str; 3],
    min_rows: usize,
    base: &Path,
) -> Option<Vec<[f64; 3]>> {
    let path = sec.key_path(key);
    let header = columns.join(",");
    let (rows, labels): (Vec<[f64; 3]>, Vec<String>) = match sec.get(key) {
        None => {
            d.error(&path, format!("missing; expected rows [{header}] inline or the path of a CSV file with header {header}"));
            return None;
        }
        Some(Value::String(file)) => {
            let file_path = base.join(file);
            let (rows, lines) = read_csv(d, &path, &file_path, columns)?;
            let labels = lines
                .iter()
                .map(|l| format!("{} line {l}", file_path.display()))
                .collect();
            (rows, labels)
        }
        Some(Value::Array(items)) => {
            let mut rows = Vec::with_capacity(items.len());
            let mut labels = Vec::with_capacity(items.len());
            let mut ok = true;
            for (i, item) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                match reader::read_row::<3>(d, &p, item, Rule::Finite, &header) {
                    Some(row) => rows.push(row),
                    None => ok = false,
                }
                labels.push(format!("row [{i}]"));
            }
            if !ok {
                return None;
            }
            (rows, labels)
        }
        Some(v) => {
            d.error(
                &path,
                format!(
                    "expected rows [{header}] or a CSV file path, found {} {}",
                    reader::type_name(v),
                    reader::show(v)
                ),
            );
            return None;
        }
    };
    if rows.len() < min_rows {
        d.error(
            &path,
            format!(
                "has {} row(s): expected at least {min_rows} rows of {header}",
                rows.len()
            ),
        );
        return None;
    }
    for i in 1..rows.len() {
        if rows[i][0] <= rows[i - 1][0] {
            d.error(
                &path,
                format!(
                    "{}: t = {} is not after the previous row's t = {}: times must increase strictly",
                    labels[i],
                    rows[i][0],
                    rows[i - 1][0]
                ),
            );
            return None;
        }
    }
    Some(rows)
}

/// Reads a CSV file with (at least) the named columns; returns the rows and their line numbers.
fn read_csv(
    d: &mut Diagnostics,
    key_path: &str,
    file: &Path,
    columns: [&str; 3],
) -> Option<(Vec<[f64; 3]>, Vec<u64>)> {
    let shown = file.display();
    if let Err(e) = super::check_input_file(file) {
        d.error(key_path, format!("cannot read {shown}: {e}"));
        return None;
    }
    let mut rdr = match csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(file)
    {
        Ok(r) => r,
        Err(e) => {
            d.error(key_path, format!("cannot read {shown}: {e}"));
            return None;
        }
    };
    let headers = match rdr.headers() {
        Ok(h) => h.clone(),
        Err(e) => {
            d.error(key_path, format!("{shown}: {e}"));
            return None;
        }
    };
    if headers.is_empty() || headers.iter().all(str::is_empty) {
        d.error(
            key_path,
            format!(
                "{shown} is empty: expected a header line {} and rows below it",
                columns.join(",")
            ),
        );
        return None;
    }
    let mut index = [0usize; 3];
    let mut missing = Vec::new();
    for (slot, name) in index.iter_mut().zip(columns) {
        match headers.iter().position(|h| h == name) {
            Some(i) => *slot = i,
            None => missing.push(name),
        }
    }
    if !missing.is_empty() {
        d.error(
            key_path,
            format!(
                "{shown} line 1: missing column(s) {}; the header is `{}`, expected the columns {}",
                missing.join(", "),
                headers.iter().collect::<Vec<_>>().join(","),
                columns.join(",")
            ),
        );
        return None;
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    let mut ok = true;
    for record in rdr.records() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                d.error(key_path, format!("{shown}: {e}"));
                return None;
            }
        };
        let line = record.position().map_or(0, |p| p.line());
        let mut row = [0.0; 3];
        for (k, &col) in index.iter().enumerate() {
            let field = record.get(col).unwrap_or("");
            match field.parse::<f64>() {
                Ok(x) if x.is_finite() => row[k] = x,
                Ok(x) => {
                    d.error(
                        key_path,
                        format!(
                            "{shown} line {line}, column {}: {x} is not finite",
                            columns[k]
                        ),
                    );
                    ok = false;
                }
                Err(_) => {
                    d.error(
                        key_path,
                        format!(
                            "{shown} line {line}, column {}: {field:?} is not a number",
                            columns[k]
                        ),
                    );
                    ok = false;
                }
            }
        }
        rows.push(row);
        lines.push(line);
    }
    ok.then_some((rows, lines))
}
