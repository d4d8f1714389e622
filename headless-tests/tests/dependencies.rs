//! The agent must never depend on bevy or rapier: the same agent flies real drones.

#[test]
fn the_agent_has_no_bevy_or_rapier_in_its_dependency_tree() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "tree",
            "-p",
            "aerie-agent",
            "-e",
            "normal",
            "--prefix",
            "none",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tree = String::from_utf8(out.stdout).unwrap();
    assert!(tree.lines().any(|l| l.starts_with("aerie-agent")), "{tree}");
    let forbidden: Vec<&str> = tree
        .lines()
        .filter(|l| l.starts_with("bevy") || l.starts_with("rapier"))
        .collect();
    assert!(forbidden.is_empty(), "the agent depends on {forbidden:?}");
}
