//! One effect = one file (issue 22): outside the tests, an effect's id is written only in its
//! own file (`src/effects/<id>.rs`, as its `ID`); everything else names it through that
//! constant or asks the effect itself. And what an effect reads of others exists.
use inerter_lab::effects::REGISTRY;
use std::path::{Path, PathBuf};

/// String literals equal to an id that are not the effect: (id, file, why).
const NOT_THE_EFFECT: &[(&str, &str, &str)] =
    &[("dean", "src/cli/geometry.rs", "the Dean number De, a field of `geometry --json`, not the effect")];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The file's code before its `#[cfg(test)]` module (a `tests.rs` file is all tests).
fn code_of(path: &Path) -> String {
    if path.file_name().is_some_and(|n| n == "tests.rs") {
        return String::new();
    }
    let s = std::fs::read_to_string(path).unwrap();
    match s.find("#[cfg(test)]") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// Every place outside tests where `"id"` is written, as "file:line".
fn places(root: &Path, files: &[PathBuf], id: &str) -> Vec<String> {
    let lit = format!("\"{id}\"");
    let mut out = Vec::new();
    for f in files {
        let rel = f.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
        for (i, line) in code_of(f).lines().enumerate() {
            if line.contains(&lit) {
                out.push(format!("{rel}:{}", i + 1));
            }
        }
    }
    out
}

#[test]
fn an_effect_id_is_written_only_in_its_own_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    let mut stray = Vec::new();
    for e in REGISTRY {
        let id = e.info().id;
        let own = format!("src/effects/{id}.rs");
        assert!(root.join(&own).is_file(), "{id}: no file {own}");
        let own_places = places(root, &files, id);
        assert!(own_places.iter().any(|p| p.starts_with(&own)), "{id}: {own} does not define its id");
        for p in own_places {
            let file = p.rsplit_once(':').unwrap().0;
            if file != own && !NOT_THE_EFFECT.iter().any(|(i, f, _)| *i == id && *f == file) {
                stray.push(format!("{id} at {p}"));
            }
        }
    }
    assert!(stray.is_empty(), "effect ids written outside their own files (use <effect>::ID): {stray:?}");
}

/// The check above catches an id written elsewhere: a line naming `stribeck` in another file.
#[test]
fn the_id_check_sees_an_id_written_elsewhere() {
    let dir = std::env::temp_dir().join(format!("effect-ids-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("src/effects")).unwrap();
    std::fs::write(dir.join("src/effects/stribeck.rs"), "pub const ID: &str = \"stribeck\";\n").unwrap();
    std::fs::write(dir.join("src/run.rs"), "fn f(m: &Model) -> bool { m.contains(\"stribeck\") }\n#[cfg(test)]\nmod t { \"coulomb\" }\n").unwrap();
    let mut files = Vec::new();
    rust_files(&dir.join("src"), &mut files);
    files.sort();
    assert_eq!(places(&dir, &files, "stribeck"), vec!["src/effects/stribeck.rs:1", "src/run.rs:1"]);
    assert!(places(&dir, &files, "coulomb").is_empty(), "test code is not counted");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_parameter_an_effect_reads_exists() {
    let names: Vec<&str> = REGISTRY.iter().flat_map(|e| e.info().params.iter().map(|p| p.name)).collect();
    for e in REGISTRY {
        for r in e.law().reads() {
            assert!(names.contains(r), "{} reads '{r}', which no effect has (parameters: {names:?})", e.info().id);
        }
    }
}
