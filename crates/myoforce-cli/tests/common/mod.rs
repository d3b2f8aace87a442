//! What the command's tests share: the pendulum and the fresh folders of the input tests, and
//! the comparison of two result folders.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

#[path = "../../../myoforce-io/tests/common/mod.rs"]
mod inputs;
#[allow(unused_imports)]
pub use inputs::{c3d_references, temp_dir, PENDULUM};
#[allow(unused_imports)]
pub use myoforce_testkit::{
    agreement, data, data_and_reference, data_root, present, python_with, reference, references,
    skip, strict, worst_of,
};

/// The `myoforce` binary run with `args`, its output.
pub fn myoforce(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_myoforce"))
        .args(args)
        .output()
        .unwrap()
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file under `dir`, relative to it, sorted (none where `dir` is absent: a command
/// killed before it made its folder, e.g. a study still checking its file).
pub fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    if !dir.exists() {
        return v;
    }
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                v.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    v.sort();
    v
}

/// The JSON with every field named in `keys` set to null; how many there were.
pub fn without(v: &mut serde_json::Value, keys: &[&str]) -> usize {
    match v {
        serde_json::Value::Object(m) => {
            let mut n = 0;
            for (k, x) in m.iter_mut() {
                if keys.contains(&k.as_str()) {
                    *x = serde_json::Value::Null;
                    n += 1;
                } else {
                    n += without(x, keys);
                }
            }
            n
        }
        serde_json::Value::Array(a) => a.iter_mut().map(|x| without(x, keys)).sum(),
        _ => 0,
    }
}
