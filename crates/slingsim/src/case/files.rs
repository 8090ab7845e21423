//! The files a case reads besides itself (`body.mesh`, `aero.table`, every sling
//! `file`), named once: the run's case copy makes them absolute, and the resume's case
//! identity hashes their contents, so both always cover the same files.

use toml::Value;

/// Calls `f(field, value)` for every field of `tree` that names a file the case reads:
/// `body.mesh` (STL), `aero.table` (coefficients) and every `file` under `sling`
/// (carrier motion tables, `sling.legs.0.anchor.motion.file`). Field paths are dotted,
/// array entries by index from 0.
pub fn visit_file_fields(tree: &mut Value, f: &mut dyn FnMut(&str, &mut Value)) {
    for (section, key) in [("body", "mesh"), ("aero", "table")] {
        if let Some(v) = tree.get_mut(section).and_then(|s| s.get_mut(key)) {
            f(&format!("{section}.{key}"), v);
        }
    }
    fn walk(v: &mut Value, at: &str, f: &mut dyn FnMut(&str, &mut Value)) {
        match v {
            Value::Table(t) => {
                for (k, x) in t.iter_mut() {
                    let here = format!("{at}.{k}");
                    if k == "file" {
                        f(&here, x);
                    } else {
                        walk(x, &here, f);
                    }
                }
            }
            Value::Array(a) => {
                for (i, x) in a.iter_mut().enumerate() {
                    walk(x, &format!("{at}.{i}"), f);
                }
            }
            _ => {}
        }
    }
    if let Some(s) = tree.get_mut("sling") {
        walk(s, "sling", f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_table_and_every_sling_file_are_named() {
        let mut tree: Value = toml::from_str(
            r#"
[body]
mesh = "box.stl"
[aero]
table = "t.csv"
[[sling.legs]]
anchor = { kind = "carrier", motion = { kind = "table", file = "m.csv" } }
[[sling.legs]]
length = 1.0
[sling.apex]
hook = { kind = "carrier", motion = { kind = "table", file = "h.csv" } }
"#,
        )
        .unwrap();
        let mut seen = Vec::new();
        visit_file_fields(&mut tree, &mut |field, v| {
            seen.push(format!("{field}={}", v.as_str().unwrap()))
        });
        seen.sort();
        assert_eq!(
            seen,
            [
                "aero.table=t.csv",
                "body.mesh=box.stl",
                "sling.apex.hook.motion.file=h.csv",
                "sling.legs.0.anchor.motion.file=m.csv"
            ]
        );
    }
}
