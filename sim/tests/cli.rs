//! `aerie fly` never writes over its input: a world file where an output would go is refused
//! before the drone flies, and the file is left as it was.

use std::process::Command;

#[test]
fn fly_refuses_an_out_folder_whose_output_would_replace_the_world_file() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("summary.json");
    let ron = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/worlds/indoor.ron"
    ))
    .unwrap();
    std::fs::write(&world, &ron).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .args(["fly", "go to the blue room", "--headless", "--world"])
        .arg(&world)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("it is the input") && err.contains("summary.json"),
        "{err}"
    );
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("result:"),
        "it flew"
    );
    assert_eq!(std::fs::read(&world).unwrap(), ron);
    assert!(!dir.path().join("trajectory.csv").exists());
}
