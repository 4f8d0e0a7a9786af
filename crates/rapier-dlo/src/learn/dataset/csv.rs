//! The CSV rows of a data set: numbers, finite, as many as the header has columns, and a whole
//! episode number last; errors name the line, the column and its name.

use super::{Dataset, DatasetError, DatasetMeta};
use std::path::Path;

/// Appends the data rows of `text` (its header already checked against `header`) to `data`.
pub(super) fn read_rows(
    path: &Path,
    text: &str,
    header: &str,
    data: &mut Dataset,
) -> Result<(), DatasetError> {
    let row_error = |line: usize, message: String| DatasetError::Row {
        file: path.to_path_buf(),
        line,
        message,
    };
    let columns = header.split(',').count();
    let d = data.meta.m * data.meta.l;
    let (p, n) = (data.meta.layout().pose_dim(), data.meta.n);
    let mut values = Vec::with_capacity(columns);
    for (k, line) in text.lines().enumerate().skip(1) {
        let line_no = k + 1;
        if line.trim().is_empty() {
            continue;
        }
        parse_row(line, header, &mut values).map_err(|m| row_error(line_no, m))?;
        if values.len() != columns {
            return Err(row_error(
                line_no,
                format!("{} columns, expected {columns}", values.len()),
            ));
        }
        data.t.push(values[0]);
        let rest = &values[1..];
        data.r.extend_from_slice(&rest[..p]);
        data.rdot.extend_from_slice(&rest[p..p + n]);
        let rest = &rest[p + n..];
        data.x.extend_from_slice(&rest[..d]);
        data.xdot.extend_from_slice(&rest[d..2 * d]);
        let episode = rest[2 * d];
        if episode < 0.0 || episode.fract() != 0.0 || episode > u32::MAX as f32 {
            return Err(row_error(
                line_no,
                format!(
                    "column {columns} (`episode`): `{episode}` is not an episode number (a whole number >= 0)"
                ),
            ));
        }
        data.episode.push(episode as u32);
    }
    Ok(())
}

/// The finite numbers of one CSV line, into `values`.
fn parse_row(line: &str, header: &str, values: &mut Vec<f32>) -> Result<(), String> {
    values.clear();
    for (c, field) in line.split(',').enumerate() {
        let v: f32 = field.trim().parse().map_err(|_| {
            format!(
                "column {} (`{}`): `{field}` is not a number",
                c + 1,
                column_name(header, c)
            )
        })?;
        if !v.is_finite() {
            return Err(format!(
                "column {} (`{}`) is not finite: {v}",
                c + 1,
                column_name(header, c)
            ));
        }
        values.push(v);
    }
    Ok(())
}

fn column_name(header: &str, c: usize) -> &str {
    header.split(',').nth(c).unwrap_or("?")
}

/// Which column of a CSV header differs from the one its sidecar implies.
pub(super) fn header_mismatch(found: &str, expected: &str, meta: &DatasetMeta) -> String {
    let dims = format!(
        "m = {} and grippers {:?} from the metadata",
        meta.m, meta.grippers
    );
    let (f, e): (Vec<&str>, Vec<&str>) =
        (found.split(',').collect(), expected.split(',').collect());
    match f.iter().zip(&e).position(|(a, b)| a.trim() != *b) {
        Some(c) => format!(
            "header column {} is `{}`, but {dims} make it `{}`; expected `{expected}`",
            c + 1,
            f[c].trim(),
            e[c]
        ),
        None => format!(
            "header has {} columns, but {dims} make {}; expected `{expected}`",
            f.len(),
            e.len()
        ),
    }
}
