use super::cli::{agent, stderr, stdout};

fn refused(args: &[&str], needle: &str) {
    let o = agent(args);
    assert!(
        !o.status.success(),
        "expected a refusal for {args:?}: {}",
        stdout(&o)
    );
    let err = stderr(&o);
    assert!(
        err.contains(needle),
        "error for {args:?} should mention {needle:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !stdout(&o).contains("plan ("),
        "no plan may be printed for {args:?}"
    );
}

#[test]
fn empty_command_is_refused() {
    refused(&["ground", "   "], "the command is empty");
}

#[test]
fn command_about_a_missing_room_is_refused() {
    refused(
        &["ground", "go to the purple room"],
        "no purple room or box",
    );
}

#[test]
fn gibberish_is_refused_not_guessed() {
    refused(&["ground", "zorblax quuxify plonk"], "no word of");
}

#[test]
fn unknown_words_do_not_crash_inference() {
    let o = agent(&["ground", "fly up 1 flibbertigibbet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("callable unit: up"), "{}", stdout(&o));
}

#[test]
fn malformed_world_file_names_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(
        &bad,
        "(name: \"x\", size: (x: 2, y: 2, z: 1), rooms: [], start: (x: 0, y: 0, z: 0), ceiling: 3)",
    )
    .unwrap();
    refused(
        &["ground", "--world", bad.to_str().unwrap(), "go up"],
        "ceiling",
    );
    std::fs::write(
        &bad,
        "(name: \"x\", size: (x: 2, y: 2, z: 1), rooms: [], start: (x: 5, y: 0, z: 0))",
    )
    .unwrap();
    refused(
        &["ground", "--world", bad.to_str().unwrap(), "go up"],
        "start (5, 0, 0) is outside the grid",
    );
    refused(
        &["ground", "--world", "/nonexistent/world.ron", "go up"],
        "cannot read world file /nonexistent/world.ron: No such file",
    );
    // A bare word is taken for a built-in name, and the refusal lists those.
    refused(
        &["ground", "--world", "indor", "go up"],
        "unknown built-in world \"indor\"; built-ins are: indoor, indoor-7x7x4",
    );
}

#[test]
fn csv_row_of_the_wrong_shape_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "up 2,fly up\nup 3,fly,up\n").unwrap();
    refused(
        &["eval", "drone", "--data", bad.to_str().unwrap()],
        "bad.csv line 2: expected 2 columns",
    );
}

#[test]
fn bad_start_cell_is_refused() {
    refused(
        &["ground", "--start", "1,2", "go to the red room"],
        "must be three integers",
    );
    refused(
        &["ground", "--start", "9,9,9", "go to the red room"],
        "outside the world or blocked",
    );
}
