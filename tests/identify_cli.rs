//! `inerter-lab fit`, `diagnose`, `campaign` as SPEC says (the built binary is run).
use inerter_lab::identify::samples;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inerter-lab"))
}

fn write_short_campaign(dir: &std::path::Path, hidden: Option<&str>, set: &[(&str, f64)]) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    let tests: Vec<(String, inerter_lab::bench::BenchTest)> = inerter_lab::bench::paper_protocol()
        .into_iter()
        .filter(|p| ["triangle-0.1hz", "sine-0.5hz", "sine-3hz", "sine-8hz", "sine-15hz"].contains(&p.name))
        .map(|p| {
            (p.name.to_string(), inerter_lab::bench::BenchTest { rate: 500.0, duration: p.test.effective_duration().min(6.0), ..p.test })
        })
        .collect();
    samples::simulate_campaign(&tests, hidden, set, (5.0, 1e-6), 3)
        .into_iter()
        .map(|(f, m, comments)| {
            let p = dir.join(f);
            let rec = inerter_lab::bench::BenchRecord { t: m.t, x: m.x, force: m.force, ..Default::default() };
            inerter_lab::bench::write_csv(&rec, &comments, std::fs::File::create(&p).unwrap()).unwrap();
            p.display().to_string()
        })
        .collect()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("inerter-lab-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn fit_and_diagnose_json_have_spec_fields() {
    let dir = tmp("turb");
    let files = write_short_campaign(&dir, Some("turbulent"), &[("re_c", 2000.0), ("k_tu", 0.6)]);
    let out = bin().arg("fit").args(&files).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["effects"], serde_json::json!(["inertance", "viscous", "quadratic", "coulomb", "offset"]));
    for p in ["b", "c1", "c2", "f0", "f_off"] {
        assert!(j["params"][p].is_f64(), "{p}");
    }
    assert!(j["nrmse"].as_f64().unwrap() > 0.0);
    let tests = j["tests"].as_array().unwrap();
    assert_eq!(tests.len(), files.len());
    for t in tests {
        assert!(t["file"].is_string() && t["nrmse"].is_f64() && t["amplitude_error"].is_f64());
    }
    let out = bin().arg("diagnose").args(&files).args(["--effects", "paper", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let d: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(d["noise_floor"].is_f64() && d["adequate"] == false && d["params"]["b"].is_f64() && d["tests"].is_array());
    let s = d["suggestions"].as_array().unwrap();
    assert_eq!(s[0]["effect"], "turbulent", "{s:?}");
    assert!(s[0]["nrmse"].is_f64() && !s[0]["evidence"].as_str().unwrap().is_empty());
    same_fields_as_the_contract(&j, &d);
    // Adding the suggestion lowers the error.
    let out = bin().arg("fit").args(&files).args(["--effects", "paper,turbulent", "--json"]).output().unwrap();
    let j2: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j2["nrmse"].as_f64().unwrap() < 0.5 * j["nrmse"].as_f64().unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_naming_file_and_line() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let good = write_short_campaign(&dir, None, &[]);
    let bad = dir.join("bad.csv");
    let mut text = String::from("# broken\ntime_s,displacement_m,force_N\n");
    for i in 0..100 {
        text.push_str(&format!("{},0,{}\n", i as f64 * 1e-3, if i == 40 { "oops".to_string() } else { "1".to_string() }));
    }
    std::fs::write(&bad, text).unwrap();
    let out = bin().arg("fit").arg(&good[0]).arg(&bad).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv:43") && err.contains("not a number"), "{err}");
    let out = bin().arg("fit").arg(dir.join("missing.csv")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().arg("diagnose").arg(&good[0]).args(["--effects", "paper,nonsense"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn campaign_lists_and_writes_samples() {
    let out = bin().args(["campaign", "--json"]).output().unwrap();
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = j["campaigns"].as_array().unwrap();
    assert!(list.len() >= 8 && list.iter().all(|c| c["synthetic"] == true));
    let dir = tmp("camp");
    let out = bin().args(["campaign", "mystery-b", "--out"]).arg(&dir).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let n = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(n, inerter_lab::bench::paper_protocol().len());
    // The list's and the written campaign's keys are the contract's, no more and no fewer.
    let written: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(keys(&j).into_iter().chain(keys(&written)).collect::<std::collections::BTreeSet<_>>(), contract_fields("campaign"));
    let out = bin().args(["campaign", "no-such"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_json_has_the_contracts_fields() {
    let out = bin().args(["bench", "--freq", "3", "--amp", "0.01", "--duration", "1", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(keys(&j), contract_fields("bench"));
    assert_eq!((j["samples"].as_u64(), j["out"].is_null()), (Some(1001), true)); // 0 to 1 s inclusive
    assert!(j["params"]["b"].as_f64().unwrap() > 0.0 && j["effects"][0].is_string());
}

/// The backticked words of the "JSON fields" cell of `subcommand`'s row in docs/contract.md.
fn contract_fields(subcommand: &str) -> std::collections::BTreeSet<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/contract.md")).unwrap();
    let row = text.lines().find(|l| l.starts_with(&format!("| `{subcommand}` |"))).unwrap_or_else(|| panic!("no row for {subcommand}"));
    let cell = row.trim_end_matches('|').rsplit(" | ").next().unwrap();
    cell.split('`').skip(1).step_by(2).map(str::to_string).collect()
}

fn keys(v: &serde_json::Value) -> std::collections::BTreeSet<String> {
    v.as_object().map(|o| o.keys().cloned().collect()).unwrap_or_default()
}

/// `fit --json` and `diagnose --json` print exactly the fields docs/contract.md names (the one
/// serde schema of `identify::output`): the top-level keys and those of a test, a check and a
/// suggestion, no more and no fewer.
fn same_fields_as_the_contract(fit: &serde_json::Value, diagnose: &serde_json::Value) {
    let printed_fit: std::collections::BTreeSet<String> = keys(fit).into_iter().chain(keys(&fit["tests"][0])).collect();
    assert_eq!(printed_fit, contract_fields("fit"), "fit --json against the contract");
    // The contract also names the status values and the signature's `proposal` and its fields
    // (checked against `Proposal` in tests/proposals.rs; null here when
    // the residual is explained), which are not keys of this output.
    let mut named = contract_fields("diagnose");
    for value in [
        "adequate",
        "missing_effect",
        "unexplained",
        "proposal",
        "definition",
        "terms",
        "stability",
        "coefficients",
        "std_errors",
        "force_shares",
    ] {
        named.remove(value);
    }
    named.extend(contract_fields("fit"));
    named.insert("adequate".into());
    let printed: std::collections::BTreeSet<String> = keys(diagnose)
        .into_iter()
        .chain(keys(&diagnose["tests"][0]))
        .chain(keys(&diagnose["checks"][0]))
        .chain(keys(&diagnose["suggestions"][0]))
        .collect();
    assert_eq!(printed, named, "diagnose --json against the contract");
}
