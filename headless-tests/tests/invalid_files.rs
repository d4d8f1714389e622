//! Every file in `scenarios/invalid/` is rejected, and the error names what is wrong: each file
//! says on its first line, `// rejects: <text>`, what the message must contain.

use aerie_headless_tests::{scenario_files, scenarios_dir, Scenario};

#[test]
fn each_invalid_scenario_is_rejected_naming_its_fault() {
    let files = scenario_files(&scenarios_dir().join("invalid")).unwrap();
    assert!(!files.is_empty());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let wanted = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// rejects: "))
            .unwrap_or_else(|| panic!("{}: first line must be `// rejects: ...`", path.display()))
            .trim()
            .to_string();
        let err = Scenario::from_file(&path)
            .and_then(|s| s.load_world(&path).map(|_| s))
            .expect_err(&format!("{} should be rejected", path.display()))
            .to_string();
        assert!(
            err.contains(&wanted),
            "{}: {err:?} does not mention {wanted:?}",
            path.display()
        );
    }
}

#[test]
fn every_valid_scenario_parses() {
    for path in scenario_files(&scenarios_dir().join("indoor")).unwrap() {
        let s = Scenario::from_file(&path).unwrap();
        s.load_world(&path).unwrap();
    }
}
