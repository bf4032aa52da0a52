//! `inerter-lab optimize` per SPEC: one JSON object with the SPEC fields; bad input exits 2.
use std::process::Command;

fn lab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(args).output().unwrap()
}

#[test]
fn optimize_json_has_spec_fields() {
    let out = lab(&["optimize", "--pop", "6", "--gens", "3", "--duration", "2", "--recheck", "1", "--road-gain", "0.1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "no progress lines with --json");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["k1", "k2", "c"] {
        assert!(v["best"][k].as_f64().unwrap() > 0.0);
    }
    for k in ["heave", "pitch", "roll"] {
        assert!(v["rms"][k].as_f64().unwrap() > 0.0);
    }
    assert!(v["objective"].as_f64().unwrap().is_finite());
    assert_eq!(v["history"].as_array().unwrap().len(), 3);
    assert_eq!(v["evaluations"].as_u64().unwrap() + v["cache_hits"].as_u64().unwrap(), 18);
    assert!(v["seconds"].as_f64().unwrap() >= 0.0);
    assert_eq!(v["recheck"]["roads"].as_array().unwrap().len(), 1);

    let table = lab(&["optimize", "--algo", "de", "--pop", "6", "--gens", "2", "--duration", "2", "--recheck", "0"]);
    assert!(table.status.success());
    assert!(String::from_utf8_lossy(&table.stderr).contains("gen"), "progress on stderr");
    assert!(String::from_utf8_lossy(&table.stdout).contains("Table 3"));
}

#[test]
fn optimize_bad_input_exits_2() {
    for args in [
        &["optimize", "--algo", "pso"][..],
        &["optimize", "--pop", "1"],
        &["optimize", "--gens", "0"],
        &["optimize", "--tracks", "three"],
        &["optimize", "--duration", "-1"],
        &["optimize", "--road-gain", "0"],
        &["optimize", "--compare", "0", "--pop", "4", "--gens", "1", "--duration", "1"],
    ] {
        let out = lab(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

/// A reader that stops early (`inerter-lab … | head`): the write fails with a broken pipe,
/// which ends the run quietly (exit 0), not in a panic.
#[test]
fn a_closed_output_pipe_is_not_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_inerter-lab"))
        .args(["optimize", "--pop", "6", "--gens", "3", "--duration", "2", "--recheck", "0", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the read end closes before the result is written
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}
