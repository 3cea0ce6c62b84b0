//! The grid design: lists of values per key, taken as their full factorial (the first key
//! varying slowest) or, with `zip = true`, paired (point i takes every list's i-th value).

use super::design::{key, Design, Errors, MAX_POINTS};
use toml_edit::{Item, Value};

/// Reads the `[grid]` table.
pub(crate) fn read(item: &Item, errs: &mut Errors) -> Option<Design> {
    let Some(t) = item.as_table_like() else {
        errs.item(
            item,
            "grid",
            "must be a table: dotted scenario keys and their lists of values",
        );
        return None;
    };
    let mut zip = false;
    let mut keys = Vec::new();
    let mut values = Vec::new();
    let before = errs.list.len();
    for (k, v) in t.iter() {
        if k == "zip" {
            match v.as_bool() {
                Some(z) => zip = z,
                None => errs.item(v, "grid.zip", "must be true or false"),
            }
            continue;
        }
        match v.as_array() {
            Some(a) if !a.is_empty() => {
                keys.push(key(errs.source, k, v));
                values.push(a.iter().cloned().collect::<Vec<Value>>());
            }
            Some(_) => errs.item(v, &format!("grid.{k}"), "must list at least one value"),
            None => errs.item(
                v,
                &format!("grid.{k}"),
                "must be a list of the values the key takes, e.g. [0.2, 0.3] (a list-valued key: a list of lists)",
            ),
        }
    }
    if keys.is_empty() && errs.list.len() == before {
        errs.item(
            item,
            "grid",
            "varies no key: give at least one \"dotted.key\" = [values]",
        );
    }
    if zip {
        if let Some(first) = values.first() {
            for (k, v) in keys.iter().zip(&values).skip(1) {
                if v.len() != first.len() {
                    let span = t.get(&k.path).and_then(Item::span);
                    errs.at(
                        span,
                        &format!("grid.{}", k.path),
                        None,
                        format!(
                            "has {} values but grid.{} has {}: with zip = true every list must be as long",
                            v.len(),
                            keys[0].path,
                            first.len()
                        ),
                    );
                }
            }
        }
    } else {
        let total = values
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.len()));
        if total.is_none_or(|n| n > MAX_POINTS) {
            errs.item(
                item,
                "grid",
                format!("makes more than {MAX_POINTS} points (the product of the lists' lengths)"),
            );
        }
    }
    (errs.list.len() == before).then_some(Design::Grid { keys, values, zip })
}

/// The points of a grid: for each point, the index into each key's list.
pub fn combinations(lengths: &[usize], zip: bool) -> Vec<Vec<usize>> {
    if lengths.is_empty() {
        return Vec::new();
    }
    if zip {
        let n = lengths.iter().copied().min().unwrap_or(0);
        return (0..n).map(|i| vec![i; lengths.len()]).collect();
    }
    let total: usize = lengths.iter().product();
    (0..total)
        .map(|mut i| {
            let mut idx = vec![0; lengths.len()];
            // The last key varies fastest.
            for (slot, &len) in idx.iter_mut().zip(lengths).rev() {
                *slot = i % len;
                i /= len;
            }
            idx
        })
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule: a grid is the full factorial with the last key fastest, or paired lists with zip.
    use super::*;

    #[test]
    fn factorial_and_zip() {
        assert_eq!(
            combinations(&[2, 3], false),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
        assert_eq!(
            combinations(&[3, 3], true),
            vec![vec![0, 0], vec![1, 1], vec![2, 2]]
        );
        assert!(combinations(&[], false).is_empty());
    }
}
