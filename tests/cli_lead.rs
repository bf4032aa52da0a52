//! The CLI commands of the foundation: geometry, bench, scenario (SPEC "Command line").
use std::process::Command;

fn lab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(args).output().expect("run inerter-lab")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = lab(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "exactly one JSON object on one line");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn geometry_json_gives_table1() {
    let v = json(&["geometry", "--json"]);
    for (k, want) in [("b", 370.4), ("c1", 790.6), ("c2", 4001.6)] {
        let got = v[k].as_f64().unwrap();
        assert!((got - want).abs() / want < 1e-3, "{k} = {got}");
    }
    for k in ["s1", "s2", "channel_length", "fluid_mass"] {
        assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
    }
}

#[test]
fn bad_geometry_exits_2_naming_the_input() {
    let out = lab(&["geometry", "--r1", "0.03", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("r1") && err.contains("smaller"), "{err}");
    assert_eq!(lab(&["geometry", "--mu", "-1"]).status.code(), Some(2));
    assert_eq!(lab(&["geometry", "--r3", "abc"]).status.code(), Some(2));
}

#[test]
fn bench_writes_a_labelled_measurement_csv() {
    let dir = std::env::temp_dir().join(format!("inerter-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("t.csv");
    let v = json(&["bench", "--wave", "triangle", "--freq", "0.1", "--amp", "0.01", "--duration", "20", "--out", file.to_str().unwrap(), "--json"]);
    assert_eq!(v["samples"], 20001);
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.starts_with("# SYNTHETIC"), "labelled synthetic");
    assert!(text.lines().any(|l| l == "time_s,displacement_m,force_N"));
    assert_eq!(lab(&["bench", "--freq", "0", "--amp", "0.01"]).status.code(), Some(2));
    assert_eq!(lab(&["bench", "--freq", "1", "--amp", "0.01", "--effects", "magic"]).status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scenario_command_reads_an_exported_scenario_and_a_link() {
    let dir = std::env::temp_dir().join(format!("inerter-scn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = inerter_lab::scenario::Scenario::default();
    s.geometry.r3 = 0.004;
    s.car.duration = 5.0;
    let file = dir.join("s.json");
    std::fs::write(&file, serde_json::to_string(&serde_json::json!({ "scenario": s, "fit": null })).unwrap()).unwrap();
    let v = json(&["scenario", file.to_str().unwrap(), "--json"]);
    let want = json(&["geometry", "--r3", "0.004", "--json"]);
    assert_eq!(v["geometry"]["b"], want["b"]);
    assert!(v["car"]["rms"]["heave"].as_f64().unwrap() > 0.0);
    let link = json(&["scenario", &format!("http://host/#{}", s.to_fragment()), "--json"]);
    assert_eq!(link["geometry"]["b"], want["b"]);
    std::fs::write(&file, r#"{"scenario": {"geometry": {"r1": 0.5}}}"#).unwrap();
    assert_eq!(lab(&["scenario", file.to_str().unwrap()]).status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}
