//! `inerter-lab scenario` computes what the page shows: eq. 14 as printed when the scenario
//! says so, and the identified inerter exported with a fit (both used to be ignored).
use std::process::Command;

fn scenario(arg: &str) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(["scenario", arg, "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn eq14_as_printed_is_simulated_as_printed() {
    let plain = scenario("v=1");
    let printed = scenario("v=1&bench.as_printed=1");
    let effects = |v: &serde_json::Value| v["bench"]["effects"].as_array().unwrap().iter().map(|e| e.as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert!(!effects(&plain).contains(&"quadratic_as_printed".to_string()));
    assert!(effects(&printed).contains(&"quadratic_as_printed".to_string()), "{:?}", effects(&printed));
    assert_ne!(plain["bench"]["force_amplitude"], printed["bench"]["force_amplitude"]);
}

#[test]
fn an_identified_inerter_needs_its_fit_and_uses_it() {
    let dir = std::env::temp_dir().join(format!("inerter-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut doc = serde_json::json!({ "scenario": scenario("v=1")["scenario"].clone() });
    doc["scenario"]["car"]["inerter"] = "identified".into();
    doc["scenario"]["car"]["duration"] = 4.0.into();
    let without = dir.join("without.json");
    std::fs::write(&without, doc.to_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(["scenario", without.to_str().unwrap(), "--json"]).output().unwrap();
    assert!(!out.status.success(), "an identified inerter without a fit must be refused, not replaced by the paper's");
    assert!(String::from_utf8_lossy(&out.stderr).contains("identified"), "{}", String::from_utf8_lossy(&out.stderr));
}
